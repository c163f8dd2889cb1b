"""The paper's numbering: its tables, figures and equations, one mapping for the repository.

The numbers are those of the paper's LaTeX source as it compiles ("Accelerating Inverse
Reinforcement Learning with Expert Bootstrapping", Wu and Choudhury): tables and figures are
numbered by the order of their floats, the appendix's included, and equations by the order of
their numbered lines (``\\nonumber`` lines take no number). Every mention of a paper table,
figure or equation in the README, the notebooks, the book and the packages' docstrings must
name one of these with its subject (``tests/toytree/test_paper_numbering.py`` checks them), and
code that prints a paper number takes it from here (``level_table``).

Each entry is ``(subject, cues)``: the cues are words of which the text around a correct
mention holds at least one (matched ignoring case, acronyms and numbers exactly); a mention
without any names another entry's subject.
"""

from __future__ import annotations

TABLES: dict[int, tuple[str, tuple[str, ...]]] = {
    1: ("iterations to recover 70% of the deterministic expert performance", ("70",)),
    2: (
        "expert performance: the average return of the demonstrations",
        (
            "expert performance",
            "demonstration performance",
            "demonstrations' return",
            "demonstrations' average return",
        ),
    ),
    3: ("iterations to recover 50% of the deterministic expert performance", ("50",)),
    4: ("iterations to recover 90% of the deterministic expert performance", ("90",)),
}
FIGURES: dict[int, tuple[str, tuple[str, ...]]] = {
    1: ("the toy tree MDP (left) and the shaky-hands results (right)", ("tree", "shaky")),
    2: ("the toy tree grid: branching 10 and 15 x eta_pi", ("tree", "eta", "branching")),
    3: (
        "MaxEntIRL's deterministic returns on 4 MuJoCo tasks",
        ("MuJoCo", "Hopper", "HalfCheetah", "Walker2d", "Ant"),
    ),
    4: ("f-IRL JS's deterministic returns on 4 MuJoCo tasks", ("JS", "Jensen")),
    5: ("MaxEntIRL's stochastic returns on 4 MuJoCo tasks", ("stochastic",)),
    6: ("deterministic returns of ERB with alpha = 1", ("alpha = 1", "alpha=1")),
    7: ("stochastic returns of ERB with alpha = 1", ("alpha = 1", "alpha=1")),
    8: ("deterministic returns of MaxEntIRL + ERB with different ERB ratios", ("ratio",)),
    9: ("stochastic returns of MaxEntIRL + ERB with different ERB ratios", ("ratio",)),
    10: ("deterministic returns, f-IRL FKL", ("FKL", "Forward KL")),
    11: ("stochastic returns, f-IRL FKL", ("FKL", "Forward KL")),
    12: ("deterministic returns, f-IRL RKL", ("RKL", "Reverse")),
    13: ("stochastic returns, f-IRL RKL", ("RKL", "Reverse")),
    14: ("deterministic returns, f-IRL JS (appendix)", ("JS", "Jensen")),
    15: ("stochastic returns, f-IRL JS (appendix)", ("JS", "Jensen")),
    16: ("the approximate forward KL divergence over time, f-IRL FKL", ("FKL", "Forward KL")),
}
EQUATIONS: dict[int, str] = {
    1: "SAC's target y(r, s', d)",
    2: "SAC's critic loss",
    3: "SAC's policy objective",
    4: "EQB's target y_E on expert transitions",
    5: "Q_m, the minimum of the twin target critics",
    6: "V_EQB, the soft maximum over a'_E and the policy's action",
    7: "the EQB critic loss",
    8: "the entropy-regularised policy objective (Section 5.1)",
    9: "V_EQB as a maximum over the meta-policy's weight w",
    10: "its closed form, the log-sum-exp",
    11: "the toy's SAC target",
    12: "the toy's tabular Q update",
    13: "the toy's EQB target",
    14: "the toy's policy objective",
    15: "the toy's policy step",
    16: "the toy's reward update",
    17: "V of the meta-policy pi_M (appendix)",
    18: "pi_M(a|s) = w pi(a|s)",
    19: "V_EQB with the entropy terms, as a maximum over w",
    20: "its derivative in w set to 0",
    21: "the optimal weight w",
    22: "V_EQB with the entropy terms, closed form",
}

# The levels of the iterations-to-X% tables (shares of the demonstrations' return, Table 2).
LEVEL_TABLES: dict[float, int] = {0.5: 3, 0.7: 1, 0.9: 4}
EXPERT_TABLE = 2


def level_table(level: float) -> int:
    """The paper's table of the iterations to ``level`` (0.5, 0.7 or 0.9) of the expert."""
    return LEVEL_TABLES[round(level, 6)]


def level_tables_text() -> str:
    """ "Tables 3, 1 and 4", the level tables in the order of 50, 70 and 90%."""
    numbers = [str(LEVEL_TABLES[level]) for level in sorted(LEVEL_TABLES)]
    return f"Tables {', '.join(numbers[:-1])} and {numbers[-1]}"
