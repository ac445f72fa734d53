"""Verification families of the dynamic branch (SPEC 2.2, 7).

Each module has ``run(output_dir, quick=False) -> bondframe.verify.rows.FamilyReport``.
"""
DYNAMIC_FAMILIES = {
    "D-relaxation": "dynamics.verify.relaxation",
    "D-conservation": "dynamics.verify.conservation",
    "D-breakage": "dynamics.verify.breakage",
    "D-impacts": "dynamics.verify.impacts",
}
