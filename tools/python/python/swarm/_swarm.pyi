"""Type stubs of the extension module ``swarm._swarm``."""

__version__: str

def role_main(argv: list[str]) -> int: ...
