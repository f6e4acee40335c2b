"""IPOPT as the transcriptions use it: its options, and a callback per iteration."""

from __future__ import annotations

from typing import Any

import casadi as ca

__all__ = ["ipopt_options", "WARM_OPTIONS", "Iterations"]


def ipopt_options(extra: dict[str, Any]) -> dict[str, Any]:
    """IPOPT's options for every transcription, with the user's on top (``max_iter`` …)."""
    options = {
        "print_time": False,
        # A trial step of IPOPT's line search may leave the closed-form IK's reach (NaN):
        # IPOPT backs off by itself; CasADi's warning about it is noise on the terminal.
        "show_eval_warnings": False,
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "ipopt.mu_strategy": "adaptive",
        "ipopt.tol": 1e-9,
        "ipopt.max_iter": 3000,
        # No parameters: no multipliers of them, and not the gradient Function that
        # gives them (the 5R's IPOPT set-up 1 ms less).
        "calc_lam_p": False,
        "no_nlp_grad": True,
    }
    options.update({f"ipopt.{k}": v for k, v in extra.items()})
    return options


#: On top of :func:`ipopt_options` when primal and dual values of a solve on the same
#: transcription start the next one.
WARM_OPTIONS = {
    "ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-8,
    "ipopt.warm_start_bound_push": 1e-9, "ipopt.warm_start_mult_bound_push": 1e-9,
    "ipopt.warm_start_slack_bound_push": 1e-9, "ipopt.mu_strategy": "monotone",
}


class Iterations(ca.Callback):
    """IPOPT's per-iteration callback: each iteration a step of the current progress task."""

    def __init__(self, name: str, nx: int, ng: int) -> None:
        ca.Callback.__init__(self)
        self.nx, self.ng, self.task = nx, ng, None
        self.construct(name, {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        size = {"f": 1, "x": self.nx, "lam_x": self.nx, "g": self.ng, "lam_g": self.ng}
        name = ca.nlpsol_out(i)
        return ca.Sparsity.dense(size[name]) if name in size else ca.Sparsity(0, 0)

    def __deepcopy__(self, memo):  # CasADi's objects are shared, not copied
        return self

    def eval(self, arg):
        if self.task is not None:
            self.task.update(objective=float(arg[ca.nlpsol_out().index("f")]))
        return [0]
