"""xacro files cannot run code, read files outside their tree, read the environment or exhaust
memory and time (issue 11); ``--trust-xacro`` gives xacro's own behaviour back.

Every payload is a real attack on xacro 2.x's ``eval``: run with ``trust_xacro=True`` the first one
does create its canary (:func:`test_trust_runs_the_payload`), so the sandbox is what stops it.
"""

from __future__ import annotations

import builtins
import json
import math
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

import kinfk
from kinfk.cli import main
from kinfk.urdf.safexml import MAX_FILE_BYTES
from kinfk.urdf.xacro.budget import Budget, Refused
from kinfk.urdf.xacro.calls import bounded, math_functions, python_functions
from kinfk.urdf.xacro.eval import Evaluator, Namespace

from conftest import REPO

NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'
SECRET_VALUE = "hunter2-canary-7f3a"  # an environment variable's value that must never be printed
FILE_CANARY = "CANARY-CONTENT-91c4"  # the content of a file outside the tree
ESCAPE = "python.vars(python.type.mro(python.type)[-1])['__getattribute__'](xacro.load_yaml, '__globals__')['os']"
BOMB_TIMEOUT_S = 120  # only so that a regression cannot hang the suite; the bombs end in a finding long before


def robot(body: str) -> str:
    return f'<robot name="r" {NS}>{body}</robot>'


def write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def refusal(path: Path, **kwargs: object) -> str:
    """The one-line message of the xacro-error finding that loading ``path`` raises."""
    with pytest.raises(kinfk.URDFSyntaxError) as info:
        kinfk.load(path, **kwargs)  # type: ignore[arg-type]
    (finding,) = info.value.findings
    assert finding.code == "xacro-error"
    message = str(info.value)
    assert "\n" not in message
    return message


# --- code execution ------------------------------------------------------------------------------
def payloads(canary: Path) -> dict[str, str]:
    run = f"system('touch {canary}')"
    return {
        "issue-11": robot(f"<link name=\"${{{ESCAPE}.{run} or 'a'}}\"/>"),
        "dunder-attribute": robot("<link name=\"${''.__class__.__mro__[1].__subclasses__()}\"/>"),
        "function-globals": robot(f"<link name=\"${{xacro.load_yaml.__globals__['os'].{run}}}\"/>"),
        "eval-substitution": robot(f"<link name=\"$(eval __import__('os').{run})\"/>"),
        "comprehension": robot('<link name="${[c for c in python.list(python.range(3))]}"/>'),
        "lambda": robot('<link name="${(lambda: 1)()}"/>'),
        "f-string": robot("<link name=\"${f'{xacro.load_yaml.__globals__}'}\"/>"),
        "format-method": robot("<link name=\"${'{0.__class__}'.format(1)}\"/>"),
        "type-method": robot('<link name="${python.str.mro()}"/>'),
        "namespace-item": robot("<link name=\"${python['type'](1)}\"/>"),
        "property-holding-type": robot('<xacro:property name="t" value="${python.type}"/><link name="${t(1)}"/>'),
    }


@pytest.mark.parametrize("name", list(payloads(Path("c"))))
def test_payload_does_not_run(name: str, tmp_path: Path) -> None:
    canary = tmp_path / "ran"
    path = write(tmp_path / "robot.urdf.xacro", payloads(canary)[name])
    refusal(path)
    assert not canary.exists()


def test_yaml_units_cannot_run_code(tmp_path: Path) -> None:
    canary = tmp_path / "ran"
    write(tmp_path / "units.yaml", f"angle: !degrees \"{ESCAPE}.system('touch {canary}') or 1\"\n")
    path = write(tmp_path / "robot.urdf.xacro", robot("<link name=\"${xacro.load_yaml('units.yaml').angle}\"/>"))
    assert "python.vars" in refusal(path)
    assert not canary.exists()


@pytest.mark.parametrize("command", [["check"], ["pose"], ["tree"], ["info"], ["chain", "--to", "a"], ["view", "--html"]])
def test_every_subcommand_refuses_the_payload(command: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    canary = tmp_path / "ran"
    path = write(tmp_path / "robot.urdf.xacro", payloads(canary)["issue-11"])
    name, *rest = command
    rest = [*rest, str(tmp_path / "page.html")] if name == "view" else rest
    assert main([name, str(path), *rest]) == 1
    captured = capsys.readouterr()
    assert "python.vars" in captured.out + captured.err and "Traceback" not in captured.err
    assert not canary.exists()


def test_trust_runs_the_payload(tmp_path: Path) -> None:
    canary = tmp_path / "ran"
    path = write(tmp_path / "robot.urdf.xacro", payloads(canary)["issue-11"])
    kinfk.load(path, trust_xacro=True)  # what xacro itself does with the file
    assert canary.exists()


# --- files ---------------------------------------------------------------------------------------
@pytest.fixture
def outside(tmp_path: Path) -> Path:
    """A folder next to the robot's, holding a yaml and a xacro file with canary content."""
    write(tmp_path / "outside" / "secret.yaml", f"token: {FILE_CANARY}\n")
    write(tmp_path / "outside" / "secret.xacro", robot(f'<link name="{FILE_CANARY}"/>'))
    return tmp_path / "outside"


def assert_refused_quietly(path: Path, capsys: pytest.CaptureFixture[str], needle: str = FILE_CANARY) -> str:
    message = refusal(path)
    assert needle not in message
    assert main(["check", str(path)]) == 1
    captured = capsys.readouterr()
    assert needle not in captured.out + captured.err and "xacro-error" in captured.out
    return message


def test_load_yaml_outside_the_tree(tmp_path: Path, outside: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for spec in (str(outside / "secret.yaml"), "../outside/secret.yaml"):
        path = write(tmp_path / "robot" / "robot.urdf.xacro", robot(f"<link name=\"${{xacro.load_yaml('{spec}').token}}\"/>"))
        assert "outside" in assert_refused_quietly(path, capsys)


@pytest.mark.parametrize("spec", ["absolute", "../outside/secret.xacro", "../outside/*.xacro", "link"])
def test_include_outside_the_tree(spec: str, tmp_path: Path, outside: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "robot").mkdir()
    if spec == "absolute":
        spec = str(outside / "secret.xacro")
    elif spec == "link":  # a symlink inside the tree that points out of it
        (tmp_path / "robot" / "inside.xacro").symlink_to(outside / "secret.xacro")
        spec = "inside.xacro"
    path = write(tmp_path / "robot" / "robot.urdf.xacro", robot(f'<xacro:include filename="{spec}"/><link name="a"/>'))
    message = assert_refused_quietly(path, capsys)
    assert path.name in message  # the including file is named, not the one refused


@pytest.mark.parametrize("kind", ["fifo", "device"])
def test_an_include_that_is_no_regular_file_is_refused(kind: str, tmp_path: Path) -> None:
    """A FIFO in the tree would block xacro's open() for ever; a link to /dev/zero would never end."""
    import os

    special = tmp_path / "robot" / "parts.xacro"
    special.parent.mkdir()
    if kind == "fifo":
        os.mkfifo(special)
    else:
        special.symlink_to("/dev/zero")
    path = write(tmp_path / "robot" / "robot.urdf.xacro", robot('<xacro:include filename="parts.xacro"/><link name="a"/>'))
    script = f"import kinfk\ntry:\n    kinfk.load({str(path)!r})\nexcept kinfk.KinfkError as err:\n    print(err)"
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=BOMB_TIMEOUT_S, cwd=REPO)
    assert "xacro-error" not in result.stderr and result.returncode == 0
    assert "not a regular file" in result.stdout or "outside" in result.stdout  # /dev/zero is also outside the tree


def test_optional_include_outside_is_still_refused(tmp_path: Path, outside: Path) -> None:
    body = f'<xacro:include filename="{outside / "secret.xacro"}" optional="true"/><link name="a"/>'
    assert "outside" in refusal(write(tmp_path / "robot" / "robot.urdf.xacro", robot(body)))


def test_reads_inside_the_tree_and_packages_work(tmp_path: Path) -> None:
    package = tmp_path / "my_description"
    write(package / "package.xml", "<package/>")
    write(package / "config" / "arm.yaml", "arm:\n  length: 0.5\n  angle: !degrees 90\n")
    write(
        package / "urdf" / "parts" / "link.xacro", robot('<xacro:macro name="part" params="n"><link name="${n}"/></xacro:macro>')
    )
    other = write(tmp_path / "elsewhere" / "tool.xacro", robot('<link name="tool"/>'))
    body = (
        '<xacro:include filename="parts/link.xacro"/>'  # below the file's folder
        '<xacro:property name="cfg" value="${xacro.load_yaml(\'../config/arm.yaml\')}"/>'  # in its package
        f'<xacro:include filename="$(find tools)/{other.name}"/>'  # a --package folder
        '<xacro:part n="l${cfg.arm.length}"/><link name="a${round(cfg.arm.angle, 6)}"/>'
        + "".join(
            f'<joint name="j{child}" type="fixed"><parent link="a${{round(cfg.arm.angle, 6)}}"/><child link="{child}"/></joint>'
            for child in ("tool", "l${cfg.arm.length}")
        )
    )
    path = write(package / "urdf" / "robot.urdf.xacro", robot(body))
    loaded = kinfk.load(path, packages={"tools": str(other.parent)})
    assert set(loaded.link_names) == {"l0.5", f"a{round(math.pi / 2, 6)}", "tool"}


def test_find_then_dot_dot_out_of_the_package(tmp_path: Path, outside: Path) -> None:
    package = tmp_path / "tools"
    write(package / "tool.xacro", robot('<link name="tool"/>'))
    body = '<xacro:include filename="$(find tools)/../outside/secret.xacro"/>'
    path = write(tmp_path / "robot" / "robot.urdf.xacro", robot(body))
    assert FILE_CANARY not in refusal(path, packages={"tools": str(package)})


def test_hidden_folders_are_not_read(tmp_path: Path) -> None:
    write(tmp_path / ".keys" / "secret.yaml", f"token: {FILE_CANARY}\n")  # $(find .keys) finds it, next to the robot
    write(tmp_path / "robot" / ".env.yaml", f"token: {FILE_CANARY}\n")
    for spec, why in (
        ("$(find .keys)/secret.yaml", "not found"),  # no package name (issue 22: nor above the robot's tree)
        ("$(find robot/../.keys)/secret.yaml", "not found"),
        (".env.yaml", "hidden"),
    ):
        path = write(tmp_path / "robot" / "robot.urdf.xacro", robot(f"<link name=\"${{xacro.load_yaml('{spec}').token}}\"/>"))
        message = refusal(path)
        assert why in message and FILE_CANARY not in message


def test_find_of_the_home_directory_opens_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    home = tmp_path / "home" / "alice"
    monkeypatch.setenv("HOME", str(home))
    write(home / "notes.yaml", f"token: {FILE_CANARY}\n")
    body = "<link name=\"${xacro.load_yaml('$(find alice)/notes.yaml').token}\"/>"  # the folder named 'alice' above the file
    message = refusal(write(home / "robots" / "robot.urdf.xacro", robot(body)))
    assert "not found" in message and FILE_CANARY not in message  # above the robot's tree (issue 22)


def test_tokenize_separators_are_characters_not_a_regex(tmp_path: Path) -> None:
    # xacro puts the separators into a regex: '(x+x+)+z' would backtrack for hours on 'xxx...y'
    body = "<link name=\"n${len(xacro.tokenize('x' * 40 + 'y', 'a]|(x+x+)+z|[b'))}\"/>"
    path = write(tmp_path / "robot.urdf.xacro", robot(body))
    result = subprocess.run(
        [sys.executable, "-m", "kinfk", "tree", str(path)], capture_output=True, text=True, cwd=REPO, timeout=BOMB_TIMEOUT_S
    )
    assert result.returncode == 0 and "n1" in result.stdout, result.stderr


# --- environment ---------------------------------------------------------------------------------
def test_env_is_not_read_unless_named(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("SECRET", SECRET_VALUE)
    path = write(tmp_path / "robot.urdf.xacro", robot('<link name="$(env SECRET)"/>'))
    assert "--xacro-env SECRET" in assert_refused_quietly(path, capsys, SECRET_VALUE)
    result = subprocess.run(
        [sys.executable, "-m", "kinfk", "check", str(path)], capture_output=True, text=True, cwd=REPO, timeout=120
    )
    assert result.returncode == 1 and SECRET_VALUE not in result.stdout + result.stderr


def test_eval_env_is_not_read_unless_named(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SECRET", SECRET_VALUE)
    path = write(tmp_path / "robot.urdf.xacro", robot("<link name=\"$(eval env('SECRET'))\"/>"))
    assert SECRET_VALUE not in refusal(path)


def test_optenv_falls_back_to_its_default(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SECRET", SECRET_VALUE)
    path = write(tmp_path / "robot.urdf.xacro", robot('<link name="$(optenv SECRET fallback)"/>'))
    assert kinfk.load(path).link_names == ("fallback",)
    assert kinfk.load(path, xacro_env=("SECRET",)).link_names == (SECRET_VALUE,)


def test_xacro_env_lets_a_named_variable_through(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("ROBOT_LINK", "base_from_env")
    path = write(tmp_path / "robot.urdf.xacro", robot('<link name="$(env ROBOT_LINK)"/>'))
    assert kinfk.load(path, xacro_env=("ROBOT_LINK",)).link_names == ("base_from_env",)
    assert main(["tree", str(path), "--xacro-env", "ROBOT_LINK"]) == 0
    assert "base_from_env" in capsys.readouterr().out


# --- --trust-xacro -------------------------------------------------------------------------------
def test_trust_xacro_restores_xacros_behaviour(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("ROBOT_LINK", "base")
    body = (
        "<link name=\"${'int' if python.type(3) == python.int else 'other'}\"/><link name=\"$(env ROBOT_LINK)_2\"/>"
        '<joint name="j" type="fixed"><parent link="base_2"/><child link="int"/></joint>'
    )
    path = write(tmp_path / "robot.urdf.xacro", robot(body))
    assert "python.type" in refusal(path)
    assert main(["check", str(path)]) == 1
    assert "python.type" in capsys.readouterr().out
    assert set(kinfk.load(path, trust_xacro=True).link_names) == {"int", "base_2"}
    assert main(["tree", str(path), "--trust-xacro"]) == 0
    assert "base_2" in capsys.readouterr().out


def test_xacro_is_restored_after_a_refusal(tmp_path: Path) -> None:
    import xacro
    from xacro import substitution_args

    before = (xacro.safe_eval, xacro.eval_all, xacro.eval_text, substitution_args._eval, substitution_args._eval_env)
    refusal(write(tmp_path / "robot.urdf.xacro", robot('<link name="${python.type}"/>')))
    after = (xacro.safe_eval, xacro.eval_all, xacro.eval_text, substitution_args._eval, substitution_args._eval_env)
    assert before == after and "open" not in vars(xacro)


# --- memory and time -----------------------------------------------------------------------------
MACRO_BOMB = robot(
    "".join(f'<xacro:macro name="m{i}"><xacro:m{i + 1}/><xacro:m{i + 1}/></xacro:macro>' for i in range(40))  # 2**40 calls
    + '<xacro:macro name="m40"><link name="x"/></xacro:macro><xacro:m0/>'
)
YAML_BOMB = "a: &a [x, x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"{c}: &{c} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n"
    for p, c in zip("abcdefgh", "bcdefghi", strict=True)
)
BOMBS = {
    "repetition": "<link name=\"${'a'*(2*10**9)}\"/>",
    "power": '<link name="${len(str(9**9**9))}"/>',
    "shift": '<link name="${1 &lt;&lt; 10**10}"/>',
    "round": '<link name="${round(5, -10**9)}"/>',
    "range": '<link name="${python.sum(python.range(10**12))}"/>',
    "nested-lists": '<link name="${len(str([[[0]*1000]*1000]*1000))}"/>',
    "percent-output": "<link name=\"${'%(k)s' * 10**5 % python.dict(k='a' * 10**5)}\"/>",
    "percent-width": "<link name=\"${'%999999999d' % 1}\"/>",
    "f-string-width": "<link name=\"$(eval f'{1:>999999999}')\"/>",  # '}' would end a ${...}
    "factorial": '<link name="${len(str(math.factorial(10**7)))}"/>',
    "nesting": '<link name="${' + "-" * 100_000 + '1}"/>',
    "macro-calls": MACRO_BOMB,
    "yaml-aliases": "<link name=\"${len(str(xacro.load_yaml('bomb.yaml')))}\"/>",
}


@pytest.mark.parametrize("name", list(BOMBS))
def test_bombs_end_in_a_finding(name: str, tmp_path: Path) -> None:
    write(tmp_path / "bomb.yaml", YAML_BOMB)
    body = BOMBS[name] if name == "macro-calls" else robot(BOMBS[name])
    path = write(tmp_path / "robot.urdf.xacro", body)
    command = [sys.executable, "-m", "kinfk", "check", "--json", str(path)]
    result = subprocess.run(command, capture_output=True, text=True, cwd=REPO, timeout=BOMB_TIMEOUT_S)
    assert result.returncode == 1 and "Traceback" not in result.stderr, result.stderr
    (record,) = json.loads(result.stdout)
    assert record["code"] == "xacro-error" and "refused" in record["message"], record


def test_the_deadline_ends_a_long_expansion() -> None:
    budget = Budget(MAX_FILE_BYTES, seconds=0.0)
    with pytest.raises(Refused, match="longer than"):
        Evaluator(budget).evaluate("1 + 1", lambda name: None)


def test_expanded_text_is_bounded(tmp_path: Path) -> None:
    # each level doubles: 2**10 links of a 1 MB name (1,023 macro calls), 1 GiB of URDF
    levels = "".join(f'<xacro:macro name="m{i}"><xacro:m{i + 1}/><xacro:m{i + 1}/></xacro:macro>' for i in range(10))
    body = levels + '<xacro:macro name="m10"><link name="${\'n\'*10**6}"/></xacro:macro><xacro:m0/>'
    path = write(tmp_path / "robot.urdf.xacro", robot(body))
    command = [sys.executable, "-m", "kinfk", "check", "--json", str(path)]
    result = subprocess.run(command, capture_output=True, text=True, cwd=REPO, timeout=BOMB_TIMEOUT_S)
    (record,) = json.loads(result.stdout)
    assert record["code"] == "xacro-error" and "bytes of text" in record["message"], record


# --- the evaluator computes what Python computes, for what it allows ------------------------------
ALLOWED = [
    "1 + 2 * 3 - 4 / 5", "2 ** 10", "7 // 2", "-7 % 3", "(1 < 2 <= 2) and not False", "1 if 0 else 'b'",
    "[1, 2][-1]", "(1, 2, 3)[1:]", "{'a': 1}['a']", "{1, 2} | {3}", "'ab' * 3", "'%5.2f' % pi", "f'{pi:.3f}'",
    "radians(90)", "math.cos(pi)", "len([1, 2])", "sorted([3, 1, 2])", "list(map(str, [1, 2]))", "sum([0.5, 1.5])",
    "python.round(2.675, 2)", "abs(-1.5)", "min(3, 1)", "int('7') + float('0.5')", "python.zip([1], [2])",
    "list(python.enumerate('ab'))", "python.any([0, 1])", "'a' in 'abc'", "str(True)", "math.factorial(10)",
]  # fmt: skip


@pytest.mark.parametrize("text", ALLOWED)
def test_evaluator_agrees_with_python(text: str) -> None:
    budget = Budget(MAX_FILE_BYTES)
    evaluator = Evaluator(budget)
    safe = bounded(evaluator.check, budget)
    python, maths = python_functions(safe), math_functions(safe)
    evaluator.allow([*python.values(), *maths.values()])
    names = {**maths, **python, "python": Namespace("python", python), "math": Namespace("math", maths)}
    got = evaluator.evaluate(text, names.__getitem__)
    oracle = {"math": math, "python": SimpleNamespace(**vars(builtins)), **vars(math)}
    expected = eval(text, oracle)  # the oracle: Python itself, on expressions without names to escape through
    assert (list(got) if isinstance(got, zip) else got) == (list(expected) if isinstance(expected, zip) else expected)
