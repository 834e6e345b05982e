"""Which of kinfk's rules do other URDF validators catch? Measured, not claimed.

For each case file in ``tests/check_cases/`` (one per rule, see ``tests/check/test_check_rules.py``) and
a few cases that need bytes or a file system (an empty file, billion laughs, a rootless cycle, a
directory, a lowered size limit, a mesh that is a directory), runs:

- ``kinfk.check.check_file``: caught when it reports the rule's code;
- urdfdom's ``check_urdf FILE`` (each one found: the Debian package, the cmeel wheel pinocchio
  installs): caught on a non-zero exit or an ``Error`` line; 10 s timeout ("hangs");
- ``yourdfpy.URDF.load(path, load_meshes=False).validate()``: caught when loading raises or
  validate() returns False; run in a forked process with the same timeout.

Prints a Markdown table; ``--write`` also puts it into ``docs/validators.md`` and the rule
catalogue into ``docs/rules.md`` (between ``<!-- table:start -->`` and ``<!-- table:end -->``).
``--write`` (or ``--corpus``) also judges the whole mutation corpus (tests/mutation_corpus.py,
about 8,000 variants; tests/oracles/test_mutation_corpus.py judges one of each class) with urdfdom 6,
urdfdom 3 and kinfk, and writes its counts into ``docs/validators.md`` (between
``<!-- corpus:start -->`` and ``<!-- corpus:end -->``); a minute or two on two cores.

    python scripts/compare_validators.py --write
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.metadata
import multiprocessing
import multiprocessing.connection
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import kinfk  # noqa: E402
import kinfk.urdf.reader  # noqa: E402
import kinfk.urdf.safexml  # noqa: E402
from kinfk.catalogue import RULES  # noqa: E402
from kinfk.check import check_file  # noqa: E402
from kinfk.check.suppress import NOT_INLINE  # noqa: E402

CASES = REPO / "tests" / "check_cases"
DOCS = REPO / "docs"
START, END = "<!-- table:start -->", "<!-- table:end -->"
CORPUS_START, CORPUS_END = "<!-- corpus:start -->", "<!-- corpus:end -->"
TIMEOUT_S = 10.0
SMALL_LIMIT = 1024  # bytes: file-too-large is measured with kinfk's limit lowered to this
CAUGHT, MISSED, HANGS, CRASHES = "✔", "✘", "hangs", "crashes"
REFUSES, COMPLAINS, LOADS = "refuses", "complains", "loads"


@dataclass(frozen=True)
class Case:
    code: str
    variant: str  # "" for the rule's own case file
    path: pathlib.Path
    small_limit: bool = False


@dataclass(frozen=True)
class CheckUrdf:
    label: str
    exe: str
    env: dict[str, str]


# --- the cases -----------------------------------------------------------------------------------
def cases(tmp: pathlib.Path) -> list[Case]:
    """Every case file plus the ones written to ``tmp``, in catalogue order."""
    found = [Case(p.stem, "", p) for p in sorted(CASES.glob("*.urdf"))]
    found += inline_cases(tmp)
    order = list(RULES)
    return sorted(found, key=lambda c: (order.index(c.code), c.variant != "", c.variant))


def inline_cases(tmp: pathlib.Path) -> list[Case]:
    empty = tmp / "empty.urdf"
    empty.write_bytes(b"")
    laughs = tmp / "laughs.urdf"
    entities = ['<!ENTITY lol0 "lol">'] + [f'<!ENTITY lol{i} "{f"&lol{i - 1};" * 10}">' for i in range(1, 10)]
    laughs.write_text("\n".join(['<?xml version="1.0"?>', "<!DOCTYPE robot [", *entities, "]>", '<robot name="&lol9;"/>']))
    rootless = tmp / "rootless_cycle.urdf"
    joints = [
        f'<joint name="{p}{c}" type="continuous"><parent link="{p}"/><child link="{c}"/></joint>' for p, c in ("ab", "bc", "ca")
    ]
    rootless.write_text("\n".join(['<robot name="r">', *(f'<link name="{n}"/>' for n in "abc"), *joints, "</robot>"]))
    directory = tmp / "directory.urdf"
    directory.mkdir()
    large = tmp / "large.urdf"
    valid = (REPO / "robots" / "planar_2r.urdf").read_text()  # one every tool accepts (see the second table)
    large.write_text(valid.replace("</robot>", "<!-- padding -->\n" * (SMALL_LIMIT // 16) + "</robot>"))
    mesh_dir = tmp / "mesh_is_a_directory"
    mesh_dir.mkdir()
    (mesh_dir / "x.stl").mkdir()
    (mesh_dir / "robot.urdf").write_text((CASES / "mesh-missing.urdf").read_text().replace("meshes/nowhere.stl", "x.stl"))
    return [
        Case("xml-invalid", "empty file", empty),
        Case("xml-doctype", "billion laughs", laughs),
        Case("tree-cycle", "no root: a -> b -> c -> a", rootless),
        Case("file-unreadable", "a directory", directory),
        Case("file-too-large", f"kinfk's limit lowered to {SMALL_LIMIT} bytes for the run", large, small_limit=True),
        Case("mesh-unreadable", "the mesh is a directory", mesh_dir / "robot.urdf"),
    ]


# --- the validators ------------------------------------------------------------------------------
@contextlib.contextmanager
def size_limit(limit: int | None) -> Iterator[None]:
    saved = kinfk.urdf.safexml.MAX_FILE_BYTES, kinfk.urdf.reader.MAX_FILE_BYTES
    if limit is not None:
        kinfk.urdf.safexml.MAX_FILE_BYTES = kinfk.urdf.reader.MAX_FILE_BYTES = limit
    try:
        yield
    finally:
        kinfk.urdf.safexml.MAX_FILE_BYTES, kinfk.urdf.reader.MAX_FILE_BYTES = saved


def run_kinfk(case: Case) -> tuple[str, str]:
    try:
        with size_limit(SMALL_LIMIT if case.small_limit else None):
            findings = check_file(case.path)
    except Exception as err:  # a crash is a result here, not a reason to stop measuring
        return CRASHES, f"{type(err).__name__}: {err}"
    errors = [f for f in findings if f.severity == "error"]
    if any(f.code == case.code for f in findings):
        mark = CAUGHT
    else:  # say what it reported instead, if anything
        mark = MISSED + (f" (as `{errors[0].code}`)" if errors and case.code else "")
    return mark, (str(errors[0]) if errors else "")


def check_urdf_tools() -> list[CheckUrdf]:
    """check_urdf from the Debian package and from the cmeel wheel, whichever are installed."""
    tools = []
    if pathlib.Path("/usr/bin/check_urdf").exists():
        version = _dpkg_version("liburdfdom-tools")
        tools.append(CheckUrdf(f"check_urdf {version} (apt)", "/usr/bin/check_urdf", dict(os.environ)))
    try:
        dist = importlib.metadata.distribution("cmeel-urdfdom")
    except importlib.metadata.PackageNotFoundError:
        dist = None
    if dist is not None:
        prefix = pathlib.Path(str(dist.locate_file("cmeel.prefix")))
        if (prefix / "bin" / "check_urdf").exists():
            env = {
                **os.environ,
                "LD_LIBRARY_PATH": os.pathsep.join(filter(None, [str(prefix / "lib"), os.environ.get("LD_LIBRARY_PATH")])),
            }
            tools.append(CheckUrdf(f"check_urdf {dist.version} (cmeel)", str(prefix / "bin" / "check_urdf"), env))
    if not tools and shutil.which("check_urdf"):
        tools.append(CheckUrdf("check_urdf", str(shutil.which("check_urdf")), dict(os.environ)))
    return tools


def _dpkg_version(package: str) -> str:
    try:
        out = subprocess.run(["dpkg-query", "-W", "-f=${Version}", package], capture_output=True, text=True, timeout=TIMEOUT_S)
    except (OSError, subprocess.TimeoutExpired):
        return "?"
    return out.stdout.strip() or "?"


def run_check_urdf(tool: CheckUrdf, case: Case) -> tuple[str, str]:
    try:
        out = subprocess.run([tool.exe, str(case.path)], capture_output=True, text=True, timeout=TIMEOUT_S, env=tool.env)
    except subprocess.TimeoutExpired:
        return HANGS, f"no answer in {TIMEOUT_S:g} s"
    if out.returncode < 0:
        return CRASHES, f"killed by signal {-out.returncode}"
    errors = [line.strip() for line in (out.stderr + out.stdout).splitlines() if "error" in line.lower()]
    caught = out.returncode != 0 or any("Error" in line for line in errors)
    return (CAUGHT if caught else MISSED), (errors[0] if errors else "")


def _yourdfpy_child(path: str, send: multiprocessing.connection.Connection) -> None:
    devnull = os.open(os.devnull, os.O_WRONLY)  # yourdfpy logs and prints; keep the table readable
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    import yourdfpy

    try:
        robot = yourdfpy.URDF.load(path, load_meshes=False)
    except BaseException as err:
        send.send((CAUGHT, f"load raises {type(err).__name__}: {err}"))
        return
    try:
        valid = robot.validate()
    except BaseException as err:
        send.send((CAUGHT, f"validate() raises {type(err).__name__}: {err}"))
        return
    errors = [str(e) for e in getattr(robot, "_errors", [])]
    send.send((MISSED if valid else CAUGHT, "" if valid else "validate() is False: " + "; ".join(errors)))


def run_yourdfpy(case: Case) -> tuple[str, str]:
    context = multiprocessing.get_context("fork")  # yourdfpy is imported once, before the forks
    receive, send = context.Pipe(duplex=False)
    process = context.Process(target=_yourdfpy_child, args=(str(case.path), send))
    process.start()
    send.close()
    ready = receive.poll(TIMEOUT_S)
    result = receive.recv() if ready else None
    process.join(1.0 if ready else 0.0)
    if process.is_alive():
        process.kill()
        process.join()
    if result is None:
        return (HANGS, f"no answer in {TIMEOUT_S:g} s") if not ready else (CRASHES, f"exit code {process.exitcode}")
    return result


_PINOCCHIO = "import sys, pinocchio; pinocchio.buildModelFromUrdf(sys.argv[1], mimic=True)"


def run_pinocchio(case: Case) -> tuple[str, str]:
    """pinocchio's URDF reader (urdfdom inside): refuses the file, complains on stderr and loads it, or neither."""
    try:
        out = subprocess.run(
            [sys.executable, "-c", _PINOCCHIO, str(case.path)], capture_output=True, text=True, timeout=TIMEOUT_S
        )
    except subprocess.TimeoutExpired:
        return HANGS, f"no answer in {TIMEOUT_S:g} s"
    if out.returncode < 0:
        return CRASHES, f"killed by signal {-out.returncode}"
    said = [line.strip() for line in out.stderr.splitlines() if line.strip() and not line.startswith(("Traceback", "  File"))]
    if out.returncode != 0:
        return REFUSES, said[-1] if said else f"exit code {out.returncode}"
    complaints = [line for line in said if "Error" in line]
    return (COMPLAINS, complaints[0]) if complaints else (MISSED, "")


def run_kinfk_load(case: Case) -> tuple[str, str]:
    """Whether ``kinfk.load`` refuses the file (a blocking error) or loads it."""
    try:
        with size_limit(SMALL_LIMIT if case.small_limit else None):
            kinfk.load(case.path)
    except kinfk.KinfkError as err:
        return REFUSES, str(err)
    except Exception as err:  # a crash is a result here
        return CRASHES, f"{type(err).__name__}: {err}"
    return LOADS, ""


# --- the tables ----------------------------------------------------------------------------------
def _cell(text: str) -> str:
    """Text safe in a Markdown table cell (GitHub would drop a bare <robot> as an HTML tag)."""
    return text.replace("|", "\\|").replace("<", "\\<").replace("\n", " ")


def comparison(tmp: pathlib.Path, why: list[str] | None = None) -> str:
    """The Markdown tables; with ``why`` a list, each tool's first complaint per case is appended to it."""
    import pinocchio
    import yourdfpy  # before the forks, so each child starts with it loaded

    tools = check_urdf_tools()
    names = [
        "kinfk check",
        "kinfk.load",
        *(t.label for t in tools),
        f"pinocchio {pinocchio.__version__}",
        f"yourdfpy {yourdfpy.__version__} validate()",
    ]
    rows = [
        "| rule | severity | what it means | " + " | ".join(names) + " |",
        "|" + "---|" * (3 + len(names)),
    ]
    for case in cases(tmp):
        rule = RULES[case.code]
        results = [run_kinfk(case), run_kinfk_load(case), *(run_check_urdf(t, case) for t in tools)]
        results += [run_pinocchio(case), run_yourdfpy(case)]
        code = f"`{case.code}`" + (f" ({case.variant})" if case.variant else "")
        rows.append(f"| {code} | {rule.severity} | {_cell(rule.title)} | " + " | ".join(r[0] for r in results) + " |")
        if why is not None:
            why += [
                f"{case.code} {case.variant}".strip() + ":",
                *(f"  {n}: {r[0]} {_short(r[1], 160)}" for n, r in zip(names, results, strict=True)),
            ]
    controls = ["", "Valid files, which each tool should accept (the first complaint is quoted):", ""]
    control_names = [n for n in names if n != "kinfk.load"]
    controls += ["| file | " + " | ".join(control_names) + " |", "|" + "---|" * (1 + len(control_names))]
    valid = [*sorted((REPO / "robots").glob("*.urdf")), CASES / "valid" / "unusual.urdf"]
    for path in valid:
        case = Case("", "", path)
        results = [run_kinfk(case), *(run_check_urdf(t, case) for t in tools), run_pinocchio(case), run_yourdfpy(case)]
        cells = [_verdict(mark, msg, i == 0) for i, (mark, msg) in enumerate(results)]
        controls.append(f"| `{path.relative_to(REPO).as_posix()}` | " + " | ".join(cells) + " |")
    measured = f"Measured with kinfk {kinfk.__version__}, " + ", ".join(names[2:]) + "; Python " + sys.version.split()[0] + "."
    legend = (
        f"{CAUGHT} reports it; {MISSED} does not (kinfk: `as CODE` names the error it reported instead); "
        f"{HANGS}: no answer in {TIMEOUT_S:g} s; {CRASHES}: killed by a signal (kinfk: an exception). "
        f"kinfk.load and pinocchio (`buildModelFromUrdf(path, mimic=True)`, urdfdom inside): {REFUSES} the file, "
        f"{LOADS} it, or {COMPLAINS} (prints an urdfdom error and loads, e.g. without that visual); "
        f"{MISSED}: pinocchio loads it without a word."
    )
    return "\n".join([measured, "", legend, "", *rows, *controls])


def _verdict(mark: str, message: str, is_kinfk: bool) -> str:
    """A valid file's cell: accepts, rejects (with the first complaint), hangs or crashes."""
    if mark in (HANGS, CRASHES):
        return mark
    rejected = bool(message) if is_kinfk else mark in (CAUGHT, REFUSES, COMPLAINS)  # kinfk: any error finding
    return f"rejects: {_cell(_short(message))}" if rejected else "accepts"


def _short(message: str, limit: int = 90) -> str:
    message = " ".join(message.replace(str(REPO) + "/", "").split())
    return message if len(message) <= limit else message[: limit - 3] + "..."


def rules_table() -> str:
    """The catalogue; the last column says whether a ``<!-- kinfk: ignore[CODE] -->`` comment can
    silence the rule (``--ignore`` and the config file silence every rule)."""
    words = {"yes": "yes", "no": "no", "kinematic": "in the kinematics"}
    rows = ["| code | severity | blocks loading | title | rationale | inline comment |", "|---|---|---|---|---|---|"]
    for r in RULES.values():
        inline = f"no: {NOT_INLINE[r.code]}" if r.code in NOT_INLINE else "yes"
        rows.append(f"| `{r.code}` | {r.severity} | {words[r.blocks]} | {_cell(r.title)} | {_cell(r.rationale)} | {inline} |")
    return "\n".join(rows)


def corpus_counts(tmp: pathlib.Path) -> str:
    """The whole mutation corpus judged (tests/mutation_judges.py), its counts in Markdown."""
    sys.path[:0] = [
        str(REPO / "tests"),
        str(REPO / "tests" / "oracles"),
    ]  # the helpers, then the test that holds the expectations
    import mutation_corpus
    import mutation_judges
    from test_mutation_corpus import BLOCKING_ALLOWED, URDFDOM3_DIFFERS

    variants = mutation_corpus.corpus()
    skipped = mutation_judges.urdfdom3_available()  # why urdfdom 3 is not judged; empty when it is
    judged = mutation_judges.judge(variants, tmp, with_urdfdom3=not skipped)
    import pinocchio

    third = "" if skipped else f", check_urdf {_dpkg_version('liburdfdom-tools')} (apt, urdfdom 3)"
    measured = (
        f"Measured with kinfk {kinfk.__version__}, pinocchio {pinocchio.__version__} (urdfdom 6 inside){third}; "
        f"corpus seed {mutation_corpus.SEED}, {len(variants):,} variants."
    )
    return measured + "\n\n" + mutation_judges.summary(judged, BLOCKING_ALLOWED, URDFDOM3_DIFFERS)


def replace_table(path: pathlib.Path, table: str, start: str = START, end: str = END) -> None:
    """Put ``table`` between the markers ``start`` and ``end`` of ``path`` (which must have them)."""
    text = path.read_text()
    if start not in text or end not in text:
        raise SystemExit(f"{path}: expected the markers {start} and {end}")
    head, rest = text.split(start, 1)
    tail = rest.split(end, 1)[1]
    path.write_text(f"{head}{start}\n{table}\n{end}{tail}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="write docs/validators.md and docs/rules.md")
    parser.add_argument("--why", action="store_true", help="also print each tool's first complaint per case")
    parser.add_argument("--corpus", action="store_true", help="only the mutation corpus (with --write: only its counts)")
    args = parser.parse_args(argv)
    why: list[str] | None = [] if args.why else None
    table = ""
    if not args.corpus:
        with tempfile.TemporaryDirectory(prefix="kinfk-compare-") as tmp:
            table = comparison(pathlib.Path(tmp), why)
        print(table)
        if why:
            print("\n" + "\n".join(why))
    counts = ""
    if args.write or args.corpus:
        with tempfile.TemporaryDirectory(prefix="kinfk-corpus-") as tmp:
            counts = corpus_counts(pathlib.Path(tmp))
        print("\n" + counts)
    if args.write:
        if table:  # not with --corpus
            replace_table(DOCS / "validators.md", table)
            replace_table(DOCS / "rules.md", rules_table())
        replace_table(DOCS / "validators.md", counts, CORPUS_START, CORPUS_END)
    return 0


if __name__ == "__main__":
    sys.exit(main())
