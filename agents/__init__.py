"""Controllers and learners for PneumaticServo-v0, batch-first (leading axis = plants).

The paper's controller (Huang & Chen): a Ziegler-Nichols PID for trial 1 (eq.(3)), the fuzzy PD
feedback (eq.(19)-(21), Table 1), the wavelet filter W* and the WILC learning law (eq.(4)-(6)),
the GA tuner of the fuzzy rules (eq.(22)-(24)); classical ILC baselines (P-type, Q-filtered)
under the same trial runner.

    from agents import WILCAgent, run_trials, tune_fuzzy_pd_ga
    from agents import methods            # the registry: methods.get("wilc-ga").build(task)
"""

from agents import methods
from agents.base import EpisodicAgent, History, TrialRecord, run_trials, trial_seeds
from agents.fuzzy_pd import PAPER_CHROMOSOME, FuzzyPD
from agents.ga import FuzzyGAResult, genetic_minimize, tune_fuzzy_pd_ga
from agents.ilc import PILCAgent, QILCAgent, tune_ilc
from agents.pid import PID, PIDAgent, grid_search_pid, ziegler_nichols
from agents.wavelet import lowpass
from agents.wilc import FuzzyFeedback, WILCAgent, WILCSpec, fuzzy_for_plant

__all__ = [
    "PAPER_CHROMOSOME",
    "PID",
    "EpisodicAgent",
    "FuzzyFeedback",
    "FuzzyGAResult",
    "FuzzyPD",
    "History",
    "PIDAgent",
    "PILCAgent",
    "QILCAgent",
    "TrialRecord",
    "WILCAgent",
    "WILCSpec",
    "fuzzy_for_plant",
    "genetic_minimize",
    "grid_search_pid",
    "lowpass",
    "methods",
    "run_trials",
    "trial_seeds",
    "tune_fuzzy_pd_ga",
    "tune_ilc",
    "ziegler_nichols",
]
