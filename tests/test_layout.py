"""The package's structure: no import cycles, small modules, a controller side that cannot see the simulation,
and a robot protocol that is exactly what the controller calls."""

import ast
import re
import subprocess
import sys
from pathlib import Path

import dressing
from dressing.interface import JointState, RobotArm

PACKAGE = Path(dressing.__file__).parent
README = PACKAGE.parent / "README.md"
REAL_ROBOT_PAGE = PACKAGE.parent / "docs" / "real_robot.md"
MAX_LINES = 600

CONTROLLER_SIDE = (
    "dressing.interface",
    "dressing.control_loop",
    "dressing.events",
    "dressing.grip",
    "dressing.arm_posture",
    "dressing.model",
    "dressing.force",
    "dressing.force_filter",
    "dressing.damped_least_squares",
    "dressing.velocity_limits",
    "dressing.control",
    "dressing.tick",
    "dressing.phases",
    "dressing.arm_geometry",
    "dressing.trajectory",
    "dressing.posture_tracking",
    "dressing.sparse_gp",
    "dressing.latent_density",
    "dressing.user_model",
    "dressing.methods",
    "dressing.pushes",
    "dressing.waypoint_progress",
    "dressing.safe_state",
    "dressing.sensor_offset",
    "dressing.garment_holder",
    "dressing.assistant",
    "dressing.postures",
)
"""The modules a real robot's controller runs (and the posture file format it reads)."""


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _runtime_nodes(node: ast.AST):
    """Every node under ``node`` except what an ``if TYPE_CHECKING:`` block holds."""
    for child in ast.iter_child_nodes(node):
        if isinstance(child, ast.If) and isinstance(child.test, ast.Name) and child.test.id == "TYPE_CHECKING":
            continue
        yield child
        yield from _runtime_nodes(child)


def imports(path: Path, modules: set[str], anywhere: bool) -> set[str]:
    """The package's modules ``path`` imports: at load time, or ``anywhere`` in it (not under TYPE_CHECKING)."""
    tree = ast.parse(path.read_text())
    nodes = _runtime_nodes(tree) if anywhere else tree.body
    found = set()
    for node in nodes:
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
            found |= {f"{node.module}.{alias.name}" for alias in node.names}
    return found & modules


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, str] = {}

    def visit(name: str, stack: list[str]) -> list[str] | None:
        state[name] = "open"
        for other in sorted(graph[name]):
            if state.get(other) == "open":
                return stack + [name, other]
            if other not in state and (cycle := visit(other, stack + [name])):
                return cycle
        state[name] = "done"
        return None

    for name in sorted(graph):
        if name not in state and (cycle := visit(name, [])):
            return cycle
    return None


def import_graph(anywhere: bool) -> dict[str, set[str]]:
    paths = {module_name(p): p for p in PACKAGE.rglob("*.py")}
    # a package's __init__ re-exporting its modules is not a dependency of those modules on it
    return {name: imports(path, set(paths), anywhere) - {name} for name, path in paths.items()}


def test_no_module_imports_itself_in_a_cycle_at_load_time():
    cycle = find_cycle(import_graph(anywhere=False))
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_no_module_imports_itself_in_a_cycle_even_in_function_bodies():
    cycle = find_cycle(import_graph(anywhere=True))
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_the_cycle_check_can_fail():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_no_module_is_over_600_lines():
    long = {module_name(p): n for p in PACKAGE.rglob("*.py") if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long, long


def test_the_controller_side_cannot_see_the_simulation():
    code = (
        f"import sys; import {', '.join(CONTROLLER_SIDE)}; dressing.model.ArmModel('right').gravity([0.0] * 7); "
        "bad = [m for m in sys.modules if m.startswith(('pybullet', 'dressing.sim', 'dressing.experiments'))]; "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    graph = import_graph(anywhere=True)
    for name in CONTROLLER_SIDE:
        seen = {m for m in graph[name] if m.startswith(("dressing.sim", "dressing.experiments"))}
        assert not seen, (name, seen)


def protocol_calls() -> set[str]:
    return {name for name in vars(RobotArm) if not name.startswith("_")} - {"_is_protocol"}


def test_the_real_robot_page_lists_exactly_the_protocol():
    listed = set(re.findall(r"^\| `(\w+)\(", REAL_ROBOT_PAGE.read_text(), flags=re.MULTILINE))
    assert listed == protocol_calls()


def test_the_readme_is_a_front_door():
    """At most 8 kB; its first two commands are the main job and the tests; the docs build; its links resolve."""
    text = README.read_text()
    assert len(text.encode()) <= 8192
    commands = re.findall(r"```bash\n(.*?)```", text, flags=re.DOTALL)
    assert commands[0].strip().endswith("dressing reproduce"), commands[0]
    assert commands[1].strip().endswith("python -m pytest"), commands[1]
    assert "python -m sphinx -W -b html docs docs/_build/html" in text
    links = re.findall(r"\]\(((?:docs|figures)/[^)#]+)\)", text)
    assert links and not [link for link in links if not (README.parent / link).is_file()]


class RecordingRobot:
    """Wraps a robot and records which of its attributes the controller side uses."""

    def __init__(self, robot):
        self._robot, self.used = robot, set()

    def __getattr__(self, name):
        self.used.add(name)
        return getattr(self._robot, name)


def test_a_trial_calls_exactly_the_protocol(monkeypatch):
    """A dressing trial (with its push, and a stale read for the safe state) reaches the robot only through RobotArm's
    calls, and uses all of them."""
    import dressing.assistant
    from dressing.experiments.faults import Fault, FaultyRobot
    from dressing.experiments.trial import TrialConfig, run_trial

    recorders = []
    original = dressing.assistant.DressingAssistant.__init__

    def wrapped(self, robot, *args, **kwargs):
        recorders.append(RecordingRobot(robot))
        original(self, recorders[-1], *args, **kwargs)

    monkeypatch.setattr(dressing.assistant.DressingAssistant, "__init__", wrapped)
    stale = Fault("stale", start=1.0, ticks=40)  # beyond the ride-through, into the safe state
    result = run_trial(
        "user1-shoulder",
        "proposed",
        "move_to_fixed",
        0,
        TrialConfig(time_limit=6.0),
        robot_wrapper=lambda robot: FaultyRobot(robot, stale),
    )
    assert result.time.size > 100 and [e["detail"]["fault"] for e in result.events if e["kind"] == "fault"]
    assert recorders[0].used == protocol_calls()


def test_the_simulated_robot_stamps_its_joint_states():
    from dressing.sim.baxter import Baxter
    from dressing.sim.scene import Scene

    with Scene() as scene:
        robot = Baxter(scene)
        assert isinstance(robot, RobotArm)
        first = robot.joint_state("right")
        assert isinstance(first, JointState) and first.position.shape == first.torque.shape == (7,)
        assert robot.joint_state("right").stamp == first.stamp  # the same measurement
        scene.step()
        assert robot.joint_state("right").stamp == first.stamp + scene.time_step


def test_every_public_function_and_class_has_a_docstring():
    missing = []
    for path in PACKAGE.rglob("*.py"):
        for node in ast.parse(path.read_text()).body:
            if (
                isinstance(node, (ast.FunctionDef, ast.ClassDef))
                and not node.name.startswith("_")
                and ast.get_docstring(node) is None
            ):
                missing.append(f"{module_name(path)}.{node.name}")
    assert not missing, missing


def layout_modules(text: str) -> set[str]:
    """The modules the layout page's tree lists under ``dressing/``, as dotted names."""
    tree = text.split("```text", 1)[1].split("```", 1)[0]
    names, folders = set(), []
    for line in tree.splitlines():
        stripped = line.lstrip()
        depth = (len(line) - len(stripped)) // 2
        entry = stripped.split()[0] if stripped else ""
        if depth == 0:
            folders = [entry.rstrip("/")] if entry == "dressing/" else []
            continue
        if not folders:
            continue
        folders = folders[:depth]
        if entry.endswith("/"):
            folders.append(entry.rstrip("/"))
        elif entry.endswith(".py"):
            names.add(".".join([*folders, entry[:-3]]))
    return names


def test_the_layout_page_lists_every_module_of_the_package_and_no_other():
    page = layout_modules((PACKAGE.parent / "docs" / "layout.md").read_text())
    modules = {module_name(p) for p in PACKAGE.rglob("*.py") if p.name != "__init__.py"}
    assert page == modules, {"not on the page": sorted(modules - page), "not in the package": sorted(page - modules)}
    assert layout_modules("```text\ndressing/\n  a.py  x\n  sub/\n    b.py  y\n```") == {"dressing.a", "dressing.sub.b"}


ROOT = PACKAGE.parent
CITED_FILE = re.compile(r"(?<![\w/])((?:docs|benchmarks|tests|sweeps|data|figures|notebooks)/[\w./+-]*\w)")
CITED_SECTION = re.compile(r"(docs/[\w-]+\.md)`*,\s*\"([^\"]+)\"")
NOT_COMMITTED = ("data/robots/", "docs/_build")
"""Paths the code cites that are not this repository's files: other repositories' (Klampt's and Rethink's robot
files) and the documentation build's output."""
CLIMBING_PATH = re.compile(r"\.\./([\w-]+)/")
"""A relative path one level up (``../docs/``): from a notebook or a site page, so it must name a folder of this
repository or of the built site."""
SITE_FOLDERS = ("api", "chapters")


def cited(text: str) -> tuple[list[str], list[tuple[str, str]]]:
    """The repository files (``docs/layout.md``, ``benchmarks/faults.py``, ...) and page sections a text cites."""
    return CITED_FILE.findall(text), CITED_SECTION.findall(text)


def is_ours(folder: str) -> bool:
    """Whether ``folder`` is a folder of this repository or of its built site."""
    return (ROOT / folder).is_dir() or folder in SITE_FOLDERS


def has_section(page: str, title: str) -> bool:
    """Whether the Markdown ``page`` has a heading, or a bold item, that begins with ``title``."""
    lines = [line.strip() for line in page.splitlines()]
    return any(line.lstrip("#").strip().startswith(title) for line in lines if line.startswith("#")) or any(
        f"**{title}" in line for line in lines
    )


def test_every_file_and_section_the_code_cites_exists():
    """Docstrings, help texts, comments and tests cite files and sections of this repository only."""
    sources = [*PACKAGE.rglob("*.py"), *(ROOT / "tests").glob("*.py"), *(ROOT / "benchmarks").glob("*.py")]
    missing = []
    for path in (p for p in sources if p != Path(__file__)):
        text = path.read_text()
        files, sections = cited(text)
        files = [f for f in files if not f.startswith(NOT_COMMITTED)]
        missing += [f"{path.name}: {f}" for f in files if not (ROOT / f).exists()]
        missing += [f"{path.name}: {p}, {t!r}" for p, t in sections if not has_section((ROOT / p).read_text(), t)]
        missing += [f"{path.name}: ../{d}/" for d in CLIMBING_PATH.findall(text) if not is_ours(d)]
        if 'README, "' in text:
            missing.append(f"{path.name}: a README section (they moved to docs/)")
    for path in [ROOT / "README.md", *(ROOT / "docs").glob("*.md"), *(ROOT / "notebooks").glob("*.ipynb")]:
        missing += [f"{path.name}: ../{d}/" for d in CLIMBING_PATH.findall(path.read_text()) if not is_ours(d)]
    assert not missing, missing
    assert cited('see ``docs/lab_notes.md``, "Eq 2\'s filter"') == (
        ["docs/lab_notes.md"],
        [("docs/lab_notes.md", "Eq 2's filter")],
    )
    assert [d for d in CLIMBING_PATH.findall("../docs/a.md, ../api/b.html, ../notes/c.md") if not is_ours(d)] == [
        "notes"
    ]
    assert has_section("## Eq 2's filter (`x`)", "Eq 2's filter") and not has_section("Eq 2's filter", "Eq 2's filter")
