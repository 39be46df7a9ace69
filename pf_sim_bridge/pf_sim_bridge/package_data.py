"""
Where the package's shipped files (data/, models/) are: beside its modules, installed unzipped.

A module of its own, not the package's __init__: run from a checkout's root, the ament package
folder shadows the install as a namespace package, whose __init__ is never read.
"""
import os


def package_file(*parts: str) -> str:
    """Return the path of a file shipped in this package, e.g. ('data', 'nao_h25.json')."""
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), *parts)
