"""Where the adapters get the physics from.

Inside a built FMU the library is vendored next to ``fmus`` in a package
whose name carries the build's content hash, so the relative import finds
exactly the code the FMU was built with, whatever else the host process has
loaded. In a development checkout the top-level ``airfoil_model`` is used.
"""
try:
    from .. import airfoil_model as lib  # type: ignore[no-redef]  # inside an FMU
except (ImportError, ValueError):
    import airfoil_model as lib  # noqa: F401 - the development checkout
