"""Every ```python block of docs/python.md, run in order in one namespace (the page's
examples build on each other), from a directory laid out as the top of the tree
(examples/, build/driver/rewardc), and checked against what the page says it prints:

- a `print(...)  # TEXT` line: one line of what that statement prints is TEXT;
- an expression statement followed by a `# TEXT` line: the value's repr is TEXT;
- a block followed by a paragraph `prints` and a plain ``` block: the block's whole output.

In TEXT, `...` stands for any text. Blocks that show a signature rather than code (one call
whose arguments are names and constants, or a call with a bare `*`, which does not compile)
are not run."""

import ast
import contextlib
import io
import pathlib
import re
import tokenize

import pytest

from conftest import REWARDC, SOURCE_DIR

DOC = SOURCE_DIR / "docs" / "python.md"


def blocks():
    """(first line, code, shown output or None) of each python block, in order."""
    lines = DOC.read_text().splitlines()
    found = []
    i = 0
    while i < len(lines):
        if lines[i].strip() == "```python":
            start = i + 1
            end = start
            while lines[end].strip() != "```":
                end += 1
            code = "\n".join(lines[start:end]) + "\n"
            shown = None
            j = end + 1
            while j < len(lines) and not lines[j].strip():
                j += 1
            if j + 1 < len(lines) and lines[j].strip() == "prints":
                k = j + 1
                while not lines[k].strip():
                    k += 1
                if lines[k].strip() == "```":
                    m = k + 1
                    while lines[m].strip() != "```":
                        m += 1
                    shown = "\n".join(lines[k + 1:m]) + "\n"
            found.append((start + 1, code, shown))
            i = end + 1
        else:
            i += 1
    return found


def is_signature(tree: ast.Module) -> bool:
    if len(tree.body) != 1 or not isinstance(tree.body[0], ast.Expr):
        return False
    call = tree.body[0].value
    return isinstance(call, ast.Call) and all(isinstance(a, ast.Name) for a in call.args) and \
        all(isinstance(k.value, ast.Constant) for k in call.keywords)


def expectations(code: str):
    """{line: TEXT} of print comments, and {line: TEXT} of `# TEXT` lines (1-based)."""
    printed, valued = {}, {}
    source = code.splitlines()
    for token in tokenize.generate_tokens(io.StringIO(code).readline):
        if token.type != tokenize.COMMENT:
            continue
        line = token.start[0]
        before = source[line - 1][:token.start[1]].strip()
        text = token.string[1:].strip()
        if before.startswith("print("):
            printed[line] = text
        elif not before:
            valued[line] = text
    return printed, valued


def matches(expected: str, got: str) -> bool:
    pattern = ".*".join(re.escape(part) for part in expected.split("..."))
    return re.fullmatch(pattern, got) is not None


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    """The shared namespace, and a directory laid out as the top of the tree."""
    top = tmp_path_factory.mktemp("top")
    (top / "examples").symlink_to(SOURCE_DIR / "examples")
    (top / "build" / "driver").mkdir(parents=True)
    (top / "build" / "driver" / "rewardc").symlink_to(pathlib.Path(REWARDC).resolve())
    return {"namespace": {"__name__": "__docs__"}, "top": top}


BLOCKS = blocks()


def test_the_page_has_examples():
    assert len(BLOCKS) > 20


@pytest.mark.parametrize("first_line, code, shown", BLOCKS,
                         ids=[f"docs/python.md:{b[0]}" for b in BLOCKS])
def test_example(page, first_line, code, shown, monkeypatch):
    try:
        tree = ast.parse(code)
    except SyntaxError:
        assert "*," in code, f"docs/python.md:{first_line}: a block that does not compile"
        return  # a signature with keyword-only arguments
    if is_signature(tree):
        return
    monkeypatch.chdir(page["top"])
    printed, valued = expectations(code)
    namespace = page["namespace"]
    whole = io.StringIO()
    for statement in tree.body:
        out = io.StringIO()
        where = f"docs/python.md:{first_line + statement.lineno - 1}"
        with contextlib.redirect_stdout(out):
            if isinstance(statement, ast.Expr):
                value = eval(compile(ast.Expression(statement.value), where, "eval"), namespace)
            else:
                exec(compile(ast.Module([statement], []), where, "exec"), namespace)
                value = None
        whole.write(out.getvalue())
        lines = out.getvalue().splitlines()
        at = 0
        for line in range(statement.lineno, statement.end_lineno + 1):
            if line in printed:
                while at < len(lines) and not matches(printed[line], lines[at]):
                    at += 1
                assert at < len(lines), (f"docs/python.md:{first_line + line - 1} shows "
                                         f"{printed[line]!r}; printed {out.getvalue()!r}")
                at += 1
        following = statement.end_lineno + 1
        if isinstance(statement, ast.Expr) and following in valued:
            assert matches(valued[following], repr(value)), (
                f"docs/python.md:{first_line + following - 1} shows {valued[following]!r}; "
                f"the value is {value!r}")
    if shown is not None:
        assert whole.getvalue() == shown, f"docs/python.md:{first_line}: the shown output"
