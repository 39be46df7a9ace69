"""Worlds the learner's candidates run in: the paper's gridworld and a Nao-like humanoid."""
import os


def package_file(*parts: str) -> str:
    """Return the path of a file shipped in this package (package data, installed unzipped)."""
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), *parts)
