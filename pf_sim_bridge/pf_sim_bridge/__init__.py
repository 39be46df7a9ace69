"""Worlds the learner's candidates run in: the paper's gridworld and a Nao-like humanoid."""
