"""Case physics without a solver or a ladder: the pipe, the rheology and the Reynolds numbers
(SPEC sections 1-2); config validation and the Scene both use it."""

from __future__ import annotations

from dataclasses import dataclass

from references import laminar

PIPE_DIAMETER = 0.040  # m, SPEC section 1
GRAVITY = (0.0, -9.81, 0.0)  # m/s2, across the pipe; flow along +x

LAMINAR_KINDS = {
    "laminar_newtonian": "newtonian", "laminar_power_law": "power_law",
    "laminar_bingham": "bingham", "laminar_hb": "herschel_bulkley",
    "turbulent_newtonian": "newtonian", "particle_laden_laminar": "power_law",
    "particle_laden_turbulent": "newtonian",
}


@dataclass(frozen=True)
class Rheology:
    """tau = tau_y + K gamma^n; Newtonian has K = mu, n = 1, tau_y = 0."""
    kind: str
    rho: float
    K: float
    n: float = 1.0
    tau_y: float = 0.0


@dataclass(frozen=True)
class Reynolds:
    value: float
    definition: str


def rheology_of(case):
    fluid = case["fluid"]
    kind = LAMINAR_KINDS[case["family"]]
    if "mu" in fluid:
        return Rheology(kind, fluid["rho"], fluid["mu"])
    return Rheology(kind, fluid["rho"], fluid["K"], fluid.get("n", 1.0), fluid.get("tau_y", 0.0))


def reynolds_numbers(rheology, U, D, tau_w):
    """Reynolds numbers with their definitions (SPEC section 2)."""
    rho, K, n = rheology.rho, rheology.K, rheology.n
    if rheology.kind == "newtonian":
        return {"Re": Reynolds(rho * U * D / K, "rho U D / mu")}
    out = {}
    if rheology.tau_y == 0:
        re_mr = rho * U ** (2 - n) * D**n / (K * 8 ** (n - 1) * ((3 * n + 1) / (4 * n)) ** n)
        out["Re"] = Reynolds(re_mr, "Metzner-Reed rho U^(2-n) D^n / (K 8^(n-1) ((3n+1)/4n)^n)")
    shear_rate_wall = ((tau_w - rheology.tau_y) / K) ** (1 / n)
    re_wall = rho * U * D / (tau_w / shear_rate_wall)
    out["Re_wall"] = Reynolds(re_wall, "rho U D / mu_app,w with mu_app,w = tau_w / gamma_w")
    out.setdefault("Re", out["Re_wall"])
    return out


def developed_flow(case):
    """(rheology, laminar wall shear stress tau_w in Pa, Reynolds numbers) of a case's fully
    developed flow at its bulk velocity U in the pipe of diameter PIPE_DIAMETER."""
    rheology = rheology_of(case)
    tau_w = laminar.hb_wall_shear_stress(case["U"], PIPE_DIAMETER / 2, rheology.K, rheology.n,
                                         rheology.tau_y)
    return rheology, tau_w, reynolds_numbers(rheology, case["U"], PIPE_DIAMETER, tau_w)
