"""The paper's section 4 reproduced next to peers: ``redarm bench`` (see ``run``)."""

from planners.reproduction.run import QUICK, BenchConfig, run_benchmark, write_outputs

__all__ = ["QUICK", "BenchConfig", "run_benchmark", "write_outputs"]
