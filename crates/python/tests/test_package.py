"""The package itself: the stubs name exactly what the native module has, every public name is
documented, the package is typed."""

import ast
import inspect
import pathlib

import softplan
from softplan import _native

PKG = pathlib.Path(softplan.__file__).parent


def stub_names():
    tree = ast.parse((PKG / "_native.pyi").read_text())
    top, robot = set(), set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            top.add(node.name)
        elif isinstance(node, ast.ClassDef) and node.name == "Robot":
            top.add("Robot")
            robot = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        elif isinstance(node, ast.AnnAssign):
            top.add(node.target.id)
    return top, robot


def test_stubs_match_the_native_module():
    top, robot = stub_names()
    native = {n for n in dir(_native) if not n.startswith("_") or n == "__version__"}
    assert top == native
    native_robot = {n for n in dir(_native.Robot) if not n.startswith("_")}
    assert robot == native_robot


def test_public_api_is_documented_and_typed():
    assert (PKG / "py.typed").exists()
    for name in softplan.__all__:
        obj = getattr(softplan, name)
        if inspect.isfunction(obj) or inspect.isclass(obj):
            assert inspect.getdoc(obj), name
    for name, member in inspect.getmembers(softplan.Robot):
        if not name.startswith("_") and (inspect.isfunction(member) or isinstance(member, property)):
            assert inspect.getdoc(member), f"Robot.{name}"
    assert softplan.__version__ == "0.1.0"


def test_exception_hierarchy():
    e = softplan.errors
    for cls in (e.RobotFileError, e.TaskError, e.InfeasibleStartError, e.SimulationError, e.SolverError, e.TrajectoryError, e.InvalidInputError):
        assert issubclass(cls, e.SoftplanError)
    assert issubclass(e.RobotFileError, e.RobotError) and issubclass(e.InfeasibleStartError, e.TaskError)
    assert issubclass(e.InvalidInputError, ValueError)
