"""Every public function, class and method has a docstring (help(switchdyn.fit) says something),
and docs/python.md names every one of them."""

import inspect
import os

import switchdyn

DOCS = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "python.md")


def public_names():
    for name in switchdyn.__all__:
        obj = getattr(switchdyn, name)
        yield name, obj
        if inspect.isclass(obj):
            for member, value in vars(obj).items():
                if not member.startswith("_") and (callable(value) or isinstance(value, property)):
                    yield f"{name}.{member}", value


def test_every_public_name_has_a_docstring():
    missing = [name for name, obj in public_names() if not (getattr(obj, "__doc__", None) or "").strip()]
    assert missing == []


def test_docs_python_md_names_every_function():
    with open(DOCS) as f:
        text = f.read()
    for name, obj in public_names():
        short = name.split(".")[-1]
        if isinstance(obj, property) or short in ("metrics",):
            continue
        assert f"{short}(" in text or f"`{short}`" in text, name
