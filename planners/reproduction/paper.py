"""The seed paper's own figures (section 4), printed beside ours and labelled as the paper's.

Hardware of the paper: Intel i3-2120, Visual C++ 6.0; means of 100 runs on scenarios it does not
publish. Reference [4] is PSO + quintic B-spline, reference [5] RRT*-based feedback planning.
"""

from __future__ import annotations

# Fig. 7 at the 30 s budget (the text of section 4.2; erratum 7: the second "[4]" is [5]).
PAPER_SUCCESS_AT_30S: dict[str, float] = {"proposed (HS)": 0.92, "ref. [4] PSO": 0.63,
                                          "ref. [5] RRT*": 0.48}

# Table 2, Eq. (16) "planning time" [s] per number of joints (erratum 8: a motion time).
PAPER_TABLE2: dict[str, tuple[float, ...]] = {
    "proposed (HS)": (12.4, 13.3, 15.4, 16.5, 17.5, 18.9),
    "ref. [4] PSO": (21.9, 23.5, 25.8, 26.9, 28.6, 29.7),
    "ref. [5] RRT*": (15.8, 16.2, 18.9, 20.8, 23.5, 21.5),
}

# Which of our planners stands for which of the paper's columns.
PAPER_COUNTERPART: dict[str, str] = {"hs-paper": "proposed (HS)", "pso": "ref. [4] PSO",
                                     "rrtstar": "ref. [5] RRT*"}
