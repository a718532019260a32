"""A law's ``control`` and ``advance`` specialised for floats by inlining ``ops``.

A law writes its nonlinear part once, with ``ops.sign``, ``ops.clip``, ``ops.where`` and
``ops.abs``, so that the same lines run on floats (:data:`~p15035_autopilot.laws.law.FLOAT_OPS`)
and on arrays (:data:`~p15035_autopilot.laws.law.ARRAY_OPS`). On floats each helper is a Python
call, and at 5 Hz x several helpers per step those calls cost more than the arithmetic.
:func:`inline_float_ops` rewrites the method's own source with each helper call replaced
by the conditional expression :class:`~p15035_autopilot.laws.law.FloatOps` evaluates, so the
result is the same float, bit for bit (tested for every registered law); the original
method stays the reference form.

Requirements on the method (else it is returned unchanged): its source is available, it
has no free variables (no closure, no zero-argument ``super()``), and its ``ops`` calls use
positional arguments. ``where``'s branches must be pure, since only the chosen one is
evaluated (FloatOps evaluates both; for pure float expressions that is the same value).
"""

from __future__ import annotations

import ast
import functools
import inspect
import textwrap
from typing import Callable

__all__ = ['inline_float_ops']


class _Inliner(ast.NodeTransformer):
    """Replace ops.sign/clip/where/abs(...) calls by what FloatOps computes."""

    def __init__(self, ops: str):
        self.ops = ops
        self.count = 0
        self.inlined = 0

    def _temp(self, value: ast.expr) -> tuple[ast.expr, ast.expr]:
        """(first use that binds a temporary, later reads of it) for ``value``."""
        if isinstance(value, (ast.Name, ast.Constant)):
            return value, value
        self.count += 1
        name = f'_ops_{self.count}'
        return (ast.NamedExpr(ast.Name(name, ast.Store()), value), ast.Name(name, ast.Load()))

    def visit_Call(self, node: ast.Call) -> ast.AST:
        self.generic_visit(node)
        func, args = node.func, node.args
        if not (isinstance(func, ast.Attribute) and isinstance(func.value, ast.Name)
                and func.value.id == self.ops) or node.keywords \
                or any(isinstance(a, ast.Starred) for a in args):
            return node
        arity = {'abs': 1, 'sign': 1, 'where': 3, 'clip': 3}.get(func.attr)
        if arity != len(args):
            return node
        self.inlined += 1
        if func.attr == 'abs':
            new: ast.expr = ast.Call(ast.Name('abs', ast.Load()), args, [])
        elif func.attr == 'where':                   # a if condition else b
            new = ast.IfExp(args[0], args[1], args[2])
        elif func.attr == 'sign':                    # 1.0 if v > 0 else (-1.0 if v < 0 else 0.0)
            first, v = self._temp(args[0])
            new = ast.IfExp(ast.Compare(first, [ast.Gt()], [ast.Constant(0.0)]),
                            ast.Constant(1.0),
                            ast.IfExp(ast.Compare(v, [ast.Lt()], [ast.Constant(0.0)]),
                                      ast.Constant(-1.0), ast.Constant(0.0)))
        else:                                        # lo if v < lo else (hi if v > hi else v)
            v_first, v = self._temp(args[0])
            lo_first, lo = self._temp(args[1])
            hi_first, hi = self._temp(args[2])
            new = ast.IfExp(ast.Compare(v_first, [ast.Lt()], [lo_first]), lo,
                            ast.IfExp(ast.Compare(v, [ast.Gt()], [hi_first]), hi, v))
        return ast.copy_location(new, node)


@functools.lru_cache(maxsize=None)
def inline_float_ops(method: Callable) -> Callable:
    """Return ``method`` (a law's plain function) with its ``ops`` calls inlined for floats.

    Parameters
    ----------
    method : function
        ``Law.control`` or ``Law.advance`` as found on the class; its parameter named
        ``ops`` is the helper namespace.

    Returns
    -------
    function
        A function of the same signature (``ops`` is still accepted, and used by any call
        that was not inlined), or ``method`` itself when it cannot be rewritten.
    """
    code = getattr(method, '__code__', None)
    if code is None or code.co_freevars or 'ops' not in code.co_varnames[:code.co_argcount]:
        return method
    try:
        source = textwrap.dedent(inspect.getsource(method))
        filename = inspect.getsourcefile(method) or '<inline>'
    except (OSError, TypeError):
        return method
    tree = ast.parse(source)
    fn = tree.body[0]
    if not isinstance(fn, ast.FunctionDef) or fn.name != method.__name__:
        return method
    fn.decorator_list = []
    inliner = _Inliner('ops')
    tree = ast.fix_missing_locations(inliner.visit(tree))
    if not inliner.inlined:
        return method
    ast.increment_lineno(tree, code.co_firstlineno - 1)   # tracebacks show the real lines
    namespace: dict = {}
    exec(compile(tree, filename, 'exec'), method.__globals__, namespace)  # noqa: S102
    inlined = namespace[method.__name__]
    inlined.__defaults__ = method.__defaults__
    inlined.__kwdefaults__ = method.__kwdefaults__
    inlined.__qualname__ = method.__qualname__ + '<floats>'
    inlined.__doc__ = method.__doc__
    return inlined
