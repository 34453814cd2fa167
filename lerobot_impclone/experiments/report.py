"""Writing the experiments' tables: CSV files and Markdown tables (numbers formatted by the caller)."""

import csv
from pathlib import Path

import numpy as np


def write_csv(path: Path, header: list[str], rows: list[list]) -> None:
    """A CSV file with one header row."""
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        writer.writerows(rows)


def markdown_table(header: list[str], rows: list[list]) -> str:
    """A GitHub Markdown table from already-formatted cells."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def sample_std(values) -> float:
    """Sample standard deviation (ddof 1; 0 for a single value), the "SD" of the paper's mean ± SD."""
    v = np.asarray(values, float)
    return float(v.std(ddof=1)) if v.size > 1 else 0.0


def mean_std(values, digits: int = 2) -> str:
    """'mean ± SD' of a sequence (sample_std)."""
    return f"{np.mean(values):.{digits}f} ± {sample_std(values):.{digits}f}"
