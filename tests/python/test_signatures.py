"""Signatures and docstrings of the module (python/src/signatures.cpp): inspect.signature works on
every public callable, with the names and defaults the bindings declare, and every public
class, function, method, overload and property has a docstring of its own."""

import ast
import inspect
import re
import types

import pytest

import rewardc
from conftest import EXAMPLES


def our_modules():
    modules = [rewardc]
    spaces = getattr(rewardc, "spaces", None)
    if isinstance(spaces, types.ModuleType):
        modules.append(spaces)
    return modules


def ours(obj):
    return (getattr(obj, "__module__", None) or "").startswith("rewardc")


# The special methods a user calls or reads about by name: the constructor, and pickling's and
# copying's (what a copy carries is for each class to say).
DOCUMENTED_DUNDERS = ("__init__", "__getstate__", "__setstate__", "__copy__", "__deepcopy__")


def public_objects():
    """(qualified name, object) for each public function and class of the package, each public
    method (with DOCUMENTED_DUNDERS) and property of those classes: what a user reaches by
    name."""
    seen = set()
    for module in our_modules():
        for name in sorted(dir(module)):
            obj = getattr(module, name)
            if name.startswith("_") or not ours(obj) or id(obj) in seen:
                continue
            seen.add(id(obj))
            where = f"{module.__name__}.{name}"
            yield where, obj
            if isinstance(obj, type):
                for member_name, member in sorted(vars(obj).items()):
                    if member_name.startswith("_") and member_name not in DOCUMENTED_DUNDERS:
                        continue
                    if member_name == "__init__" and not callable(member):
                        continue
                    yield f"{where}.{member_name}", member


def callables():
    for where, obj in public_objects():
        if isinstance(obj, property):
            continue
        if isinstance(obj, type) and issubclass(obj, BaseException):
            continue  # raised, not called: their signature is BaseException's
        if isinstance(obj, (staticmethod, classmethod)):
            obj = obj.__func__
        if callable(obj):
            yield where, obj


def test_the_walk_finds_the_bindings():
    names = {where for where, _ in callables()}
    for expected in ("rewardc.Agent", "rewardc.Agent.__init__", "rewardc.Agent.act",
                     "rewardc.Agent.observe", "rewardc.Environment.reset", "rewardc.check",
                     "rewardc.train", "rewardc.GymAdapter.step"):
        assert expected in names


def name_only(value):
    return value if isinstance(value, str) else ""


@pytest.mark.parametrize("where,obj", list(callables()), ids=name_only)
def test_every_public_callable_has_a_signature(where, obj):
    signature = inspect.signature(obj)
    if isinstance(obj, type):
        assert "self" not in signature.parameters, f"{where}: {signature}"


def parameters(obj):
    return [(p.name, p.kind.name, p.default) for p in inspect.signature(obj).parameters.values()]


E = inspect.Parameter.empty


def test_agent_constructor():
    params = parameters(rewardc.Agent)
    assert params[:4] == [("spec", "POSITIONAL_OR_KEYWORD", E),
                          ("defines", "POSITIONAL_OR_KEYWORD", None),
                          ("arbiter", "KEYWORD_ONLY", None),
                          ("learner", "KEYWORD_ONLY", "q")]
    named = {name: (kind, default) for name, kind, default in params}
    assert named["alpha"] == ("KEYWORD_ONLY", 0.1)
    assert named["fit_weights"] == ("KEYWORD_ONLY", [])
    assert named["relabel"] == ("KEYWORD_ONLY", False)
    assert named["replay"] == ("KEYWORD_ONLY", 0)
    assert list(named)[-1] == "replay"
    # The same as __init__'s, with self first and positional only.
    init = parameters(rewardc.Agent.__init__)
    assert init[0] == ("self", "POSITIONAL_ONLY", E) and init[1:] == params


def test_functions_and_methods():
    assert str(inspect.signature(rewardc.check)) == "(spec, defines=None)"
    assert rewardc.check.__text_signature__ == "(spec, defines=None)"
    assert str(inspect.signature(rewardc.evaluate)) == (
        "(spec, observation=None, action=None, defines=None, *, previous=None)")
    assert parameters(rewardc.compile)[2] == ("namespace", "KEYWORD_ONLY", "")
    assert str(inspect.signature(rewardc.Environment)) == (
        "(name, spec=None, defines=None, *, step_cap=0, render_mode='ansi')")
    agent = rewardc.Agent(EXAMPLES / "fruit.rwd")
    # Bound, a method loses self and keeps the rest.
    assert str(inspect.signature(agent.begin_episode)) == "(obs)"
    assert str(inspect.signature(rewardc.Agent.begin_episode)) == "(self, /, obs)"
    env = rewardc.Environment("fruit", EXAMPLES / "fruit.rwd")
    reset = inspect.signature(env.reset)
    assert [p.kind.name for p in reset.parameters.values()] == ["KEYWORD_ONLY"] * len(
        reset.parameters)
    assert reset.parameters["seed"].default is None
    # The names are the ones the bindings take by keyword.
    assert rewardc.check(spec=EXAMPLES / "fruit.rwd", defines=None)["task"] == "fruit"


def test_the_docstring_follows_the_signature():
    doc = rewardc.check.__doc__
    assert doc and not doc.startswith("check("), doc
    assert "spec: handle" not in doc and "-> dict" not in doc


def overload_entries(doc):
    """[(signature line, its text)] of an overloaded function's docstring."""
    entries = []
    for block in re.split(r"\n(?=\d+\. )", doc.split("Overloaded function.", 1)[1].strip()):
        head, _, text = block.partition("\n")
        entries.append((head, text.strip()))
    return entries


def test_overloads_are_listed_with_their_own_signatures():
    observe = rewardc.Agent.observe
    assert str(inspect.signature(observe)) == "(self, /, *args, **kwargs)"
    entries = overload_entries(observe.__doc__)
    assert len(entries) >= 2
    heads = [head for head, _ in entries]
    assert "1. observe(next_obs, terminated=False, truncated=False)" in heads[0]
    assert any(h.endswith(". observe(obs, action, next_obs, terminated, truncated=False)")
               for h in heads)


def owner(where):
    """The class of a member by its qualified name (rewardc.spaces.Box too), from the package
    down."""
    found = rewardc
    for part in where.split(".")[1:-1]:
        found = getattr(found, part)
    return found


def documented(where, obj):
    if isinstance(obj, (staticmethod, classmethod)):
        obj = obj.__func__
    if not callable(obj) and not isinstance(obj, property):
        # A plain class attribute (Gymnasium's metadata) has no docstring of its own (its
        # __doc__ is its type's): its class's docstring must say what it holds.
        owner_doc = owner(where).__doc__ or ""
        return owner_doc if where.rsplit(".", 1)[1] in owner_doc else None
    if where.endswith(".__init__") and isinstance(obj, types.FunctionType):
        # A Python class's constructor: its class's docstring documents it (help() shows the
        # two together). A binding's __init__ needs its own, which says what each argument is.
        return obj.__doc__ or owner(where).__doc__
    return obj.__doc__


@pytest.mark.parametrize("where,obj", list(public_objects()), ids=name_only)
def test_every_public_object_has_a_docstring(where, obj):
    doc = documented(where, obj)
    assert doc and doc.strip(), f"{where} has no docstring"
    if "Overloaded function." in doc:
        for head, text in overload_entries(doc):
            # Each overload's line is a signature that Python reads, and has its own text.
            signature = head.split(". ", 1)[1]
            ast.parse(f"def f{signature[signature.index('('):]}: pass")
            assert text, f"{where}: the overload {head!r} has no docstring"


def test_every_shape_of_binding():
    # rewardc._rewardc._signature_cases (python/src/signatures.cpp): the shapes the bindings
    # may take that the public API has no example of yet.
    from rewardc._rewardc import _signature_cases as cases
    assert str(inspect.signature(cases.positional)) == "(a, b, /, c, d=2)"
    assert cases.positional(1, 2, c=3) == 8
    assert str(inspect.signature(cases.star)) == "(a, *args, b=1, **kwargs)"
    assert cases.star(1, 2, 3, b=4, z=5) == 7
    assert str(inspect.signature(cases.unnamed)) == "(arg0, arg1, /)"
    # A default that is not a literal is `...`; literals read back equal.
    defaults = inspect.signature(cases.defaults).parameters
    assert defaults["inf"].default is Ellipsis and defaults["obj"].default is Ellipsis
    assert defaults["text"].default == "it's\n" and defaults["nested"].default == [[1], []]
    shape = cases.Shape
    assert str(inspect.signature(shape)) == "(*args, **kwargs)"
    heads = [head for head, _ in overload_entries(shape.__init__.__doc__)]
    assert heads == ["1. Shape()", "2. Shape(n)"]
    assert str(inspect.signature(shape.make)) == "(n)"
    assert isinstance(vars(shape)["make"], staticmethod)
    assert str(inspect.signature(shape.make(3).scaled)) == "(k=1)"
    assert [head for head, _ in overload_entries(shape.pick.__doc__)] == [
        "1. pick(k)", "2. pick(name)"]
    for entry in (cases.positional, cases.star, shape.make, shape.scaled):
        assert entry.__doc__ and not entry.__doc__.startswith(entry.__name__), entry.__doc__
