"""A hostile user at the command line: every command fed random bytes, truncated and mutated valid
files, huge and deeply nested values, and output paths that are its input, read-only, missing or
in /proc.

Each case runs the command in this process (``topofind.cli.main``) and asserts: no traceback and
no internal error (exit 3); a refusal is one message line on stderr (a sequence error may add its
indented context: the text and a caret) with the documented exit code; the inputs are
byte-identical afterwards; and no new file is left, except a declared output when the command
succeeds. ``HYPOTHESIS_PROFILE=ci`` runs a derandomised sample (well under a minute);
``HYPOTHESIS_PROFILE=dev`` tries more. The cases tried per command are counted and printed at
the end of the module (``pytest -s``), or written as JSON to ``$TOPOFIND_FUZZ_COUNTS``.
"""

from __future__ import annotations

import io
import json
import os
import random
import re
import tempfile
from collections import Counter
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from topofind.cli import main
from topofind.engine.examples import grid
from topofind.formats import write_mesh

DATA = Path(__file__).parents[1] / "data"
LIBRARY = Path(__file__).parents[2] / "rules"

CASES: Counter = Counter()  # hostile cases tried, per command
TRACEBACKS: Counter = Counter()  # cases that printed a traceback or ended in an internal error
REFUSED = {1, 2, 4}  # refused, bad input, computation: the documented codes of a refusal


def _examples(share: int) -> int:
    """This test's share of the loaded profile's examples (ci 60, dev 400, default 100)."""
    return max(3, settings.default.max_examples * share // 60)


def fuzz(share: int = 10):
    return settings(max_examples=_examples(share), deadline=None, database=None,
                    suppress_health_check=list(HealthCheck))


# ----------------------------------------------------------------------------------- seeds


@pytest.fixture(scope="module")
def seeds(tmp_path_factory):
    """The valid files the hostile ones are made from, by kind."""
    d = tmp_path_factory.mktemp("seeds")
    write_mesh(grid(3, 2, size=4.0), d / "coarse.json")
    with redirect_stdout(io.StringIO()):
        assert main(["densify", str(d / "coarse.json"), "-n", "2", "-o", str(d / "dense.json")]) == 0
        assert main(["pattern", str(d / "dense.json"), "--op", "dual", "-o", str(d / "pattern.json")]) == 0
    rule = (LIBRARY / "J.rule").read_text().replace("rule J ", "rule Jfuzz ", 1)
    out = {
        "coarse": (d / "coarse.json").read_bytes(),
        "dense": (d / "dense.json").read_bytes(),
        "pattern": (d / "pattern.json").read_bytes(),
        "domain": (DATA / "domains" / "rectangle.json").read_bytes(),
        "rule": rule.encode(),
        "frame": (DATA / "frames" / "dome30.json").read_bytes(),
        "study": b'[study]\nname = "s"\nexample = "british-museum"\n[[design]]\nname = "a"\nsequence = ""\n',
        "design": b'[design]\nname = "d"\nexample = "british-museum"\ntarget_length = 1.6\n',
    }
    return out


# What each command reads (the kind of seed), how it is called with that input at IN and an output
# folder OUT, and which of its arguments are outputs (files the command may write on success).
COMMANDS = {
    "info": ("coarse", lambda i, o: ["info", i], []),
    "info --json": ("coarse", lambda i, o: ["info", i, "--json"], []),
    "apply": ("coarse", lambda i, o: ["apply", i, "-s", "J@(0,1)", "-o", f"{o}/out.json"], ["out.json"]),
    "enumerate": ("coarse", lambda i, o: ["enumerate", i, "-s", "J", "--max", "3"], []),
    "densify": ("coarse", lambda i, o: ["densify", i, "-n", "2", "-o", f"{o}/out.json"], ["out.json"]),
    "pattern": ("dense", lambda i, o: ["pattern", i, "--op", "ambo", "-o", f"{o}/out.json"], ["out.json"]),
    "relax": ("dense", lambda i, o: ["relax", i, "--iterations", "2", "-o", f"{o}/out.json"], ["out.json"]),
    "formfind": ("dense", lambda i, o: ["formfind", i, "--method", "fdm", "-o", f"{o}/out.json"], ["out.json"]),
    "metrics": ("pattern", lambda i, o: ["metrics", i], []),
    "decompose": ("domain", lambda i, o: ["decompose", i, "--spacing", "1.5", "-o", f"{o}/out.json"], ["out.json"]),
    "check": ("rule", lambda i, o: ["check", i], []),
    "rules": ("rule", lambda i, o: ["rules", "--rules-dir", str(Path(i).parent)], []),
    "frame": ("frame", lambda i, o: ["frame", i, "--no-buckling"], []),
    "explore": ("study", lambda i, o: ["explore", i, "-o", f"{o}/study"], None),
    "design": ("design", lambda i, o: ["design", i, "-o", f"{o}/design"], None),
}
# explore and design fed a file that still parses would run a whole study: they get only the
# hostile cases that cannot parse (`None` outputs: success is itself a failure of the test)

SUFFIX = {"rule": ".rule", "study": ".toml", "design": ".toml"}


def run_case(command: str, data: bytes, name: str | None = None) -> tuple[int, str]:
    """Run ``command`` on ``data`` in a fresh folder; check the invariants; return (code, stderr)."""
    kind, argv, outputs = COMMANDS[command]
    CASES[command] += 1
    with tempfile.TemporaryDirectory(prefix="fuzz-") as folder:
        work = Path(folder, "in")
        work.mkdir()
        target = work / (name or f"input{SUFFIX.get(kind, '.json')}")
        target.write_bytes(data)
        before = _listing(folder)
        code, err = _run(command, argv(str(target), folder))
        assert target.read_bytes() == data, f"{command}: the input was changed"
        new = _listing(folder) - before
        if code == 0:
            assert outputs is not None, f"{command} accepted a hostile file:\n{data[:300]!r}"
            assert {p.rsplit("/", 1)[-1] for p in new} <= set(outputs) | {"study", "design"}, new
        else:
            assert not new, f"{command} failed and left {sorted(new)}"
    return code, err


def _listing(folder) -> set[str]:
    return {os.path.relpath(os.path.join(r, f), folder) for r, ds, fs in os.walk(folder) for f in fs + ds}


def _run(command: str, argv: list[str]) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    try:
        with redirect_stdout(out), redirect_stderr(err):
            code = main(argv)
    except SystemExit as exc:  # argparse
        code = exc.code
    except BaseException:
        TRACEBACKS[command] += 1
        raise
    text = err.getvalue()
    if "Traceback" in text or code == 3:
        TRACEBACKS[command] += 1
    assert "Traceback" not in text, text
    assert code != 3, text
    assert code in {0} | REFUSED, (code, text)
    if code != 0:
        assert_one_message(text)
    return code, text


def assert_one_message(text: str) -> None:
    lines = text.rstrip("\n").split("\n")
    # "topofind COMMAND: ...", or a rule file's "path:line:column: ..." (check, verify)
    assert lines[0].startswith("topofind") or re.match(r"\S.*:\d+:\d+: \S", lines[0]), text
    # only a sequence's context (the text, a caret) may follow the message, indented
    assert all(ln.startswith("  ") for ln in lines[1:]), text
    assert len(lines) <= 3, text


# ------------------------------------------------------------------------------ hostile files

NUMBER = re.compile(rb"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")
POISONS = [
    b"9" * 5000, b"-" + b"7" * 4400, b"1e400", b"-1e309", b"1e308", b"1e-320", b"NaN", b"Infinity",
    b'"1.5"', b"null", b"true", b"[]", b"{}", b"[" * 5000 + b"]" * 5000, b'{"a":' * 3000 + b"1" + b"}" * 3000,
    b"0", b"-1", b"1.5", b"3" * 19, b'"' + b"x" * 100000 + b'"',
]
TOML_POISONS = [
    b"x = " + b"9" * 5000, b"x = " + b"[" * 3000 + b"]" * 3000, b"x = 1e400", b"x = nan", b'name = "' + b"\x00" + b'"',
    b"[study]\n" * 3, b"[[design]]\nname = " + b"1" * 5000, b'[design]\nspacing = "' + b"9" * 5000 + b'"',
    b"[study]\nname = {a = " * 500, b"\xff\xfe\x00", b"[densify]\ntarget_length = -1e308",
]


@st.composite
def poisoned(draw, data: bytes):
    """``data`` with one of its numbers replaced by a huge, nested or wrong value."""
    spots = [m.span() for m in NUMBER.finditer(data)]
    poison = draw(st.sampled_from(POISONS))
    if not spots:
        return poison
    a, b = draw(st.sampled_from(spots))
    return data[:a] + poison + data[b:]


@st.composite
def mutated(draw, data: bytes):
    """``data`` with a few bytes overwritten, inserted or deleted."""
    out = bytearray(data)
    for _ in range(draw(st.integers(1, 6))):
        i = draw(st.integers(0, max(len(out) - 1, 0)))
        what = draw(st.sampled_from(["flip", "insert", "delete"]))
        byte = draw(st.sampled_from([*b'{}[]",:-.0123456789eE \n', 0, 255, ord("a")]))
        if what == "flip" and out:
            out[i] = byte
        elif what == "insert":
            out.insert(i, byte)
        elif out:
            del out[i]
    return bytes(out)


def hostile(kind: str, seed: bytes):
    if kind in ("study", "design"):  # never parses: see COMMANDS
        return st.one_of(
            st.binary(max_size=600).map(lambda b: b"\xff" + b),
            st.sampled_from(TOML_POISONS).map(lambda p: seed + b"\n" + p),
        )
    return st.one_of(
        st.binary(max_size=2000),
        st.integers(0, max(len(seed) - 1, 0)).map(lambda k: seed[:k]),
        mutated(seed),
        poisoned(seed),
    )


FILE_COMMANDS = [c for c in COMMANDS if c not in ("explore", "design")]
FAST = {"info", "info --json", "check", "rules", "metrics", "apply", "enumerate"}


@pytest.mark.parametrize("command", list(COMMANDS))
def test_hostile_input_files(command, seeds):
    kind = COMMANDS[command][0]
    share = 12 if command in FAST else (4 if command in ("frame", "decompose", "explore", "design") else 7)

    @fuzz(share)
    @given(data=hostile(kind, seeds[kind]))
    def case(data):
        run_case(command, data)

    case()


@pytest.mark.parametrize("command", FILE_COMMANDS)
def test_random_bytes_are_bad_input(command, seeds):
    """Bytes that are no file of any kind: exit 2, always."""

    @fuzz(5)
    @given(data=st.binary(min_size=1, max_size=300).filter(lambda b: not b.strip().startswith((b"{", b"["))))
    def case(data):
        code, _ = run_case(command, b"\x00" + data)
        assert code == 2

    case()


def test_an_empty_file_is_bad_input_for_every_command(seeds):
    for command in COMMANDS:
        if command not in ("check", "rules"):  # an empty rule file is valid: it defines no rules
            assert run_case(command, b"")[0] == 2, command


# ----------------------------------------------------------------------------- hostile values

SEQUENCES = st.one_of(
    st.text(max_size=200),
    st.integers(100, 6000).map(lambda n: "[" * n + "J" + "]" * n),
    st.integers(19, 5000).map(lambda n: f"J@({'9' * n},1)"),
    st.integers(1, 3000).map(lambda n: "-".join(["J"] * n) + "-"),
    st.sampled_from(["", " ", "J@", "J@(0,1", "[J+]", "J@(-1,0)", "J@(0,1)-" * 500, "\x00", "J@(0,0)"]),
)


def test_hostile_sequences(seeds):
    @fuzz(20)
    @given(sequence=SEQUENCES, command=st.sampled_from(["apply", "enumerate"]))
    def case(sequence, command):
        COMMANDS[f"{command} -s"] = ("coarse", lambda i, o: [command, i, "-s", sequence], [])
        code, _ = run_case(f"{command} -s", seeds["coarse"])
        assert code in REFUSED | {0}

    case()


NUMBERS = st.one_of(st.sampled_from(["9" * 5000, "1e400", "-1e400", "nan", "inf", "-inf", "1e308", "0", "-0",
                                     "-1", "x", "", "1" * 19, "0x10", "1_000"]), st.text(max_size=30))


def test_hostile_numbers_in_arguments(seeds):
    options = [("densify", ["-n"], "coarse"), ("densify", ["-t"], "coarse"), ("densify", ["--faces"], "coarse"),
               ("densify", ["-n", "2", "-s"], "coarse"), ("relax", ["--iterations"], "dense"),
               ("relax", ["--damping"], "dense"), ("formfind", ["--q"], "dense"), ("formfind", ["--load"], "dense"),
               ("formfind", ["--iterations"], "dense"), ("decompose", ["--spacing"], "domain"),
               ("enumerate", ["-s", "J", "--max"], "coarse")]

    @fuzz(25)
    @given(option=st.sampled_from(options), value=NUMBERS)
    def case(option, value):
        command, flag, kind = option
        if flag[-1] == "-s" and command == "densify":
            value = f"0={value}"
        name = f"{command} {flag[-1]}"
        writes = command != "enumerate"
        COMMANDS[name] = (kind, lambda i, o: [command, i, *flag, value] + (["-o", f"{o}/out.json"] if writes else []),
                          ["out.json"] if writes else [])
        run_case(name, seeds[kind])

    case()


# ------------------------------------------------------------------------------ hostile outputs

WRITERS = {  # command -> (kind of input, argv with input IN and output OUT)
    "apply": ("coarse", lambda i, out: ["apply", i, "-s", "J@(0,1)", "-o", out]),
    "densify": ("coarse", lambda i, out: ["densify", i, "-n", "2", "-o", out]),
    "densify --draw": ("coarse", lambda i, out: ["densify", i, "-n", "2", "-o", os.path.dirname(i) + "/d.json", "--draw", out]),
    "pattern": ("dense", lambda i, out: ["pattern", i, "--op", "ambo", "-o", out]),
    "pattern --draw": ("dense", lambda i, out: ["pattern", i, "--op", "dual", "-o", os.path.dirname(i) + "/p.json", "--draw", out]),
    "relax": ("dense", lambda i, out: ["relax", i, "-o", out]),
    "formfind": ("dense", lambda i, out: ["formfind", i, "-o", out]),
    "decompose": ("domain", lambda i, out: ["decompose", i, "-o", out]),
    "decompose --draw": ("domain", lambda i, out: ["decompose", i, "--draw", out]),
    "enumerate": ("coarse", lambda i, out: ["enumerate", i, "-s", "J", "-o", out]),
    "verify": ("rule", lambda i, out: ["verify", i, "--examples", "1", "-o", out]),
    "table1": ("coarse", lambda i, out: ["table1", "-o", out]),
    "design": ("design", lambda i, out: ["design", i, "-o", out]),
    "explore": ("study", lambda i, out: ["explore", i, "-o", out]),
}
FOLDER_OUTPUTS = {"enumerate", "verify", "table1", "design", "explore"}
UNWRITABLE_ROOTS = [p for p in ("/proc", "/sys") if os.path.isdir(p)]


def bad_outputs(command: str, inp: Path, folder: Path) -> dict[str, str]:
    """Output paths this command must refuse, by what is wrong with them."""
    ext = ".png" if command.endswith("--draw") else ".json"
    other = folder / f"other{ext}"
    other.write_text('{"outer": [[0, 0], [1, 0], [1, 1]]}' if ext == ".json" else "not a picture")
    link = folder / f"hardlink{inp.suffix}"
    os.link(inp, link)
    sym = folder / f"symlink{inp.suffix}"
    sym.symlink_to(inp)
    cases = {
        "missing folder under a file": str(inp / f"x{ext}"),
        "in /proc": f"/proc/topofind-fuzz/x{ext}",
    }
    for root in UNWRITABLE_ROOTS:
        cases[f"read-only {root}"] = f"{root}/x{ext}"
    if os.geteuid() != 0:  # root writes into a read-only folder anyway
        ro = folder / "ro"
        ro.mkdir()
        ro.chmod(0o555)
        cases["read-only folder"] = str(ro / f"x{ext}")
    if command in FOLDER_OUTPUTS:
        cases["an existing file"] = str(other)
    else:
        cases.update({"the input": str(inp), "a hard link to the input": str(link),
                      "a symbolic link to the input": str(sym), "a folder": str(folder),
                      "an existing file of another kind": str(other)})
        if not command.endswith("--draw"):
            cases["the input, relative"] = os.path.relpath(inp)
    return cases


@pytest.mark.parametrize("command", list(WRITERS))
def test_hostile_output_paths(command, seeds):
    kind, argv = WRITERS[command]
    with tempfile.TemporaryDirectory(prefix="fuzz-out-") as tmp:
        folder = Path(tmp)
        inp = folder / f"input{SUFFIX.get(kind, '.json')}"
        inp.write_bytes(seeds[kind])
        for what, out in bad_outputs(command, inp, folder).items():
            before = {p: p.read_bytes() if p.is_file() else None for p in folder.rglob("*")}
            COMMANDS.setdefault(f"{command} -o", (kind, None, []))
            CASES[f"{command} -o"] += 1
            code, err = _run(f"{command} -o", argv(str(inp), out))
            assert code == 2, (what, code, err)
            after = {p: p.read_bytes() if p.is_file() else None for p in folder.rglob("*")}
            assert after == before, f"{command} -o {what}: files changed"
        # the same with --force: an input is never overwritten, a folder never written into
        if command not in FOLDER_OUTPUTS:
            code, err = _run(f"{command} -o", argv(str(inp), str(inp)) + ["--force"])
            assert code == 2 and inp.read_bytes() == seeds[kind], err


def test_force_replaces_a_file_of_another_kind(seeds, tmp_path):
    inp = tmp_path / "coarse.json"
    inp.write_bytes(seeds["coarse"])
    other = tmp_path / "domain.json"
    other.write_bytes(seeds["domain"])
    code, err = _run("densify", ["densify", str(inp), "-n", "2", "-o", str(other)])
    assert code == 2 and "domain JSON" in err and "--force" in err and other.read_bytes() == seeds["domain"]
    code, _ = _run("densify", ["densify", str(inp), "-n", "2", "-o", str(other), "--force"])
    assert code == 0 and json.loads(other.read_text())["format"] == "topofind/dense-mesh"
    code, _ = _run("densify", ["densify", str(inp), "-n", "3", "-o", str(other)])  # now the same kind
    assert code == 0


def test_apply_in_place(seeds, tmp_path):
    inp = tmp_path / "coarse.json"
    inp.write_bytes(seeds["coarse"])
    code, err = _run("apply", ["apply", str(inp), "-s", "J@(0,1)", "-o", str(inp)])
    assert code == 2 and "is the input" in err and inp.read_bytes() == seeds["coarse"]
    code, _ = _run("apply", ["apply", str(inp), "-s", "J@(0,1)", "--in-place"])
    assert code == 0 and inp.read_bytes() != seeds["coarse"]
    code, err = _run("apply", ["apply", str(inp), "-s", "J@(0,1)", "--in-place", "-o", str(tmp_path / "x.json")])
    assert code == 2 and "not allowed with" in err


def test_verify_hostile_rule_files(seeds):
    """verify runs hypothesis itself (no nesting): a seeded sample of the same hostile files."""
    rng = random.Random(15)
    seed = seeds["rule"]
    COMMANDS["verify"] = ("rule", lambda i, o: ["verify", i, "--examples", "2", "-o", o], [])
    n = _examples(6)
    for k in range(n):
        if k % 3 == 0:
            data = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 400)))
        elif k % 3 == 1:
            data = seed[: rng.randrange(len(seed))]
        else:
            data = bytearray(seed)
            for _ in range(rng.randint(1, 4)):
                data[rng.randrange(len(data))] = rng.choice(b'{}();:"9\n')
            data = bytes(data)
        run_case("verify", data)
    for n_digits in (50, 5000):
        run_case("verify", seed.replace(b"replace", b"where valence(a) < " + b"9" * n_digits + b";\n  replace", 1))


@pytest.fixture(scope="module", autouse=True)
def report():
    yield
    counts = {"cases": dict(sorted(CASES.items())), "tracebacks": dict(TRACEBACKS), "total": sum(CASES.values())}
    path = os.environ.get("TOPOFIND_FUZZ_COUNTS")
    if path:
        Path(path).write_text(json.dumps(counts, indent=2))
    print(f"\nfuzz: {counts['total']} hostile cases, {sum(TRACEBACKS.values())} tracebacks; per command "
          f"{counts['cases']}")
