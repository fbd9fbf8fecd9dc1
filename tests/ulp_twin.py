"""A module's "other CPU" twin: its numpy code run with every transcendental result moved
by one ulp.

Why: numpy dispatches its own SIMD ``exp``, ``log``, ``sinh``, ``arcsinh``, ``power``, ...
on some CPUs (AVX-512: ~11 % of ``arcsinh`` values differ in the last bit from the C
library that the numba kernels call), so a compiled kernel and its numpy formulation agree
only to a tolerance that depends on how the computation amplifies last-bit differences.
:func:`ulp_twin` re-executes a module's source with

* every numpy transcendental (``exp``, ``log``, ``log1p``, ``expm1``, ``sinh``, ``cosh``,
  ``tanh``, ``arcsinh``, ``arccosh``, ``arctan``, ``arctan2``, ``sin``, ``cos``, ``tan``,
  ``power``) and
* every ``**`` of the source (rewritten as a call of the perturbed ``power``)

moved up or down by one ulp in a seeded random half of their entries, so a test can show
that its tolerance covers a libm that differs from this machine's in the last bit, whatever
CPU the suite runs on. Exact zeros stay zero (``0 ** 2``, ``sin 0``: every libm returns
them). Correctly rounded operations (``+ - * /``, ``sqrt``, ``hypot``)
are left alone: IEEE 754 fixes them on every CPU.
"""

from __future__ import annotations

import ast
import inspect
import types

import numpy as np

TRANSCENDENTALS = ("exp", "log", "log1p", "expm1", "sinh", "cosh", "tanh", "arcsinh",
                   "arccosh", "arctan", "arctan2", "sin", "cos", "tan", "power")


def _perturbed(func, rng):
    def moved(*args, **kwargs):
        out = func(*args, **kwargs)
        arr = np.asarray(out)
        if arr.dtype.kind != "f" or arr.size == 0:
            return out
        direction = np.where(rng.random(arr.shape) < 0.5, np.inf, -np.inf)
        new = np.where((rng.random(arr.shape) < 0.5) & np.isfinite(arr) & (arr != 0.0),
                       np.nextafter(arr, direction), arr)
        target = kwargs.get("out")
        if target is not None:
            target = target[0] if isinstance(target, tuple) else target
            target[...] = new
            return target
        return new if isinstance(out, np.ndarray) else new.dtype.type(new[()])
    return moved


def _numpy_twin(rng) -> types.ModuleType:
    twin = types.ModuleType("numpy_one_ulp_off")
    twin.__dict__.update({k: getattr(np, k) for k in dir(np) if not k.startswith("__")})
    for name in TRANSCENDENTALS:
        setattr(twin, name, _perturbed(getattr(np, name), rng))
    return twin


class _PowerToCall(ast.NodeTransformer):
    """``a ** b`` -> ``np.power(a, b)`` (numpy's ``**`` on arrays is that ufunc)."""

    def visit_BinOp(self, node):
        self.generic_visit(node)
        if isinstance(node.op, ast.Pow):
            func = ast.Attribute(value=ast.Name("np", ast.Load()), attr="power", ctx=ast.Load())
            return ast.copy_location(ast.Call(func=func, args=[node.left, node.right],
                                              keywords=[]), node)
        return node


def ulp_twin(module: types.ModuleType, seed: int = 0, **replace) -> types.ModuleType:
    """A fresh copy of ``module`` whose numpy transcendentals and ``**`` are one ulp off in
    a random half of their results (seeded). ``replace`` overrides module globals in the
    copy (e.g. another twin that the module calls)."""
    tree = _PowerToCall().visit(ast.parse(inspect.getsource(module)))
    ast.fix_missing_locations(tree)
    twin = types.ModuleType(module.__name__ + "_ulp_twin")
    twin.__dict__["__file__"] = module.__file__
    exec(compile(tree, module.__file__, "exec"), twin.__dict__)  # noqa: S102 - our own source
    twin.np = _numpy_twin(np.random.default_rng(seed))
    twin.__dict__.update(replace)
    return twin
