"""Simulation of the delayed closed loop (1), (2), (6): the RKMK4 integrator and its histories
(:mod:`.simulate`), the compiled numba kernel (:mod:`.kernel`), the paper's presets
(:mod:`.presets`), TOML scenarios (:mod:`.scenario`) and the ``simulate --json`` record
(:mod:`.records`).
"""

__all__ = ["simulate", "kernel", "presets", "scenario", "records"]
