"""Where the package's models live, for an editable install and for a wheel alike."""

from pathlib import Path

from pydrake.multibody.parsing import Parser

_PACKAGE_DIR = Path(__file__).resolve().parent.parent


def models_dir() -> Path:
    """The folder holding `package.xml` of the `tactile_drake` model package.

    In a source tree (editable install) that is the top-level `models/`; a wheel ships the
    same folder as `tactile_drake/models/`.
    """
    for candidate in (_PACKAGE_DIR / "models", _PACKAGE_DIR.parent / "models"):
        if (candidate / "package.xml").is_file():
            return candidate
    raise FileNotFoundError(
        f"the tactile_drake models were not found next to {_PACKAGE_DIR}; reinstall the package"
    )


def make_parser(plant, packages: dict | None = None) -> Parser:
    """A Parser for `plant` that resolves `package://tactile_drake/...` URLs, and those of
    `packages` ({package name: folder}) where given."""
    parser = Parser(plant)
    package_map = parser.package_map()
    if not package_map.Contains("tactile_drake"):
        package_map.AddPackageXml(str(models_dir() / "package.xml"))
    for name, folder in (packages or {}).items():
        if not package_map.Contains(name):
            package_map.Add(name, str(folder))
    return parser


def examples_dir() -> Path:
    """The source tree's `examples/` folder (the shipped scenarios live there)."""
    path = _PACKAGE_DIR.parent / "examples"
    if not path.is_dir():
        raise FileNotFoundError(f"examples/ not found next to {_PACKAGE_DIR}; use a source checkout")
    return path
