"""The 40-section binning lives in pipebench.binning (it is the result contract); this name is
kept for code written against the old place."""

from pipebench.binning import *  # noqa: F401,F403
