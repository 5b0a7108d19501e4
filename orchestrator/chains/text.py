"""A chain's derivation as text or LaTeX, step by step, as the paper does it."""

import sympy as sp


def derivation_text(der, latex=False):
    """The derivation of a chain, step by step, as the paper does it."""
    spec = der.spec
    names = {}
    if latex:
        for q, qd, qdd in zip(der.q, der.qd, der.qdd):
            base = sp.latex(q)
            names[qd] = r"\dot{%s}" % base
            names[qdd] = r"\ddot{%s}" % base

    def show(expr):
        if latex:
            return sp.latex(expr, symbol_names=names)
        return sp.pretty(expr, use_unicode=False, wrap_line=False)

    out: list[str] = []

    def section(title):
        out.append("" if not out else "")
        out.append(("%% %s" if latex else "== %s ==") % title)

    def item(label, expr):
        if latex:
            out.append(r"\[ %s = %s \]" % (label, show(expr)))
        else:
            out.append("%s =" % label)
            out.append(show(expr))

    section("chain %s: %s" % (spec.name, spec.description))
    joint_list = ", ".join("%s (%s, rate %s)" % (j.name, j.type, j.rate) for j in spec.joints)
    out.append(("%% joints: %s" if latex else "joints: %s") % joint_list)
    section("link transforms A_i, eq. (4)")
    for i, A in enumerate(der.A, 1):
        item("A_{%d}" % i if latex else "A_%d" % i, A)
    section("chain transforms H_i = A_1 ... A_i, eq. (5)")
    for i, H in enumerate(der.H, 1):
        item("H_{%d}" % i if latex else "H_%d" % i, H)
    section("Jacobians of the mass centres, eqs (6)-(7)")
    for body, (Jv, Jw) in der.jacobians.items():
        item(r"J_{v,\mathrm{%s}}" % body.replace("_", r"\_") if latex else "Jv(%s)" % body, Jv)
        item(r"J_{\omega,\mathrm{%s}}" % body.replace("_", r"\_") if latex else "Jw(%s)" % body, Jw)
    section("inertia matrix D(q), eqs (8), (11)")
    item("D", der.D)
    section("Christoffel matrix C(q, q'), eq. (12)")
    item("C", der.C)
    section("potential energy V and its gradient, eq. (9)")
    item("V", der.V)
    item(r"\partial V / \partial q" if latex else "dV/dq", der.gradV)
    section("Euler-Lagrange equations D q'' + C q' + dV/dq = tau, eqs (10), (13)-(15)")
    for (lhs, rhs), j in zip(der.equations(), spec.joints):
        if latex:
            out.append(r"\[ %s = %s \quad (%s) \]" % (show(lhs), show(rhs), j.name))
        else:
            out.append("%s:  %s = %s" % (j.name, sp.sstr(lhs), sp.sstr(rhs)))
    return "\n".join(out)
