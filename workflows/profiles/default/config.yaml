# Local runs: snakemake --profile workflows/profiles/default fig06
cores: 2
rerun-incomplete: true
keep-going: true
printshellcmds: true
