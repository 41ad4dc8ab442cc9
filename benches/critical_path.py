#!/usr/bin/env python3
"""Critical path of one generated function by a latency model.

    benches/critical_path.py MODULE.rs FUNCTION [--chain]

Reads the `let` statements and `out[..] =` assignments of FUNCTION in a
module written by `eomgen generate` (one function without `_partN` helpers),
parses each right-hand side (+ - * / unary minus, parentheses, numbers,
names, `eomgen_runtime::math::sin(x)` / `cos(x)`, and the methods `.sin()`,
`.cos()`, `.sqrt()`, `.powi(k)` of older modules),
and prints the operation count and the longest latency-weighted path to an
output: add, sub and mul 3 cycles, div 13, sqrt 13, powi 6, sin or cos 47
(x86-64 without FMA, Zen-class core; inputs ready at 0; sin/cos as
measured by `cargo bench -p eomgen-runtime --bench trig` on Zen 5, less the
chain's own 6 cycles: the pair of one angle about 48 cycles, sin alone 44,
cos alone 48; session 8's kernels, before they were kept scalar, 60-62 for
the pair, and the implementation before session 8 89-91). `--chain` also prints the statements
along that path. The evaluation order of each
expression is the emitted one (rustc keeps floating-point order), so this
says how much of a call is latency rather than throughput: compare the path
with operations / 4.
"""
import re
import sys

LAT = {'+': 3, '-': 3, '*': 3, '/': 13}
CALL_LAT = {'sin': 47, 'cos': 47, 'sqrt': 13, 'powi': 6}
TOKEN = re.compile(r'\s*(\d+\.\d*(?:e-?\d+)?|\d+|eomgen_runtime::math::(?:sin|cos)|eomgen_runtime::libm::\w+'
                   r'|\.(?:sin|cos|sqrt)\(\)|\.powi\(-?\d+\)|\w+|[-+*/(),\[\]])')


def function_body(src, name):
    m = re.search(r'fn ' + name + r'\b.*?\{(.*?)\n    \}\n', src, re.S)
    if not m:
        sys.exit(f'critical_path.py: no function {name}')
    return m.group(1)


class Parser:
    """Recursive descent over one expression; returns (latency, ops)."""

    def __init__(self, toks, depth):
        self.toks, self.pos, self.depth, self.ops = toks, 0, depth, 0

    def peek(self):
        return self.toks[self.pos] if self.pos < len(self.toks) else None

    def next(self):
        self.pos += 1
        return self.toks[self.pos - 1]

    def atom(self):
        t = self.next()
        if t == '(':
            d = self.expr()
            self.next()
        elif t == '-':
            d = self.atom()
        elif t.startswith('eomgen_runtime::'):
            self.next()  # (
            d = self.expr() + CALL_LAT.get(t.rsplit('::', 1)[1], 13)
            self.next()  # )
            self.ops += 1
        elif re.match(r'\d', t):
            d = 0
        else:
            d = self.depth.get(t, 0)
        while self.peek() and self.peek().startswith('.'):
            m = self.next()
            self.ops += 1
            d += CALL_LAT[m[1:].split('(')[0]]
        return d

    def term(self):
        d = self.atom()
        while self.peek() in ('*', '/'):
            op = self.next()
            d = max(d, self.atom()) + LAT[op]
            self.ops += 1
        return d

    def expr(self):
        d = self.term()
        while self.peek() in ('+', '-'):
            op = self.next()
            d = max(d, self.term()) + LAT[op]
            self.ops += 1
        return d


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    body = function_body(open(sys.argv[1]).read(), sys.argv[2])
    stmts = re.findall(r'(?:let (?:mut )?(\w+)|(out(?:\[\d+\])+))\s*=\s*(.*?);', body, re.S)
    depth, pred, ops = {}, {}, 0
    for name, out, rhs in stmts:
        if rhs.lstrip().startswith(('[', '*', '&', 'self')):
            continue  # destructuring of inputs, `out` itself, calls of parts
        toks = TOKEN.findall(rhs)
        p = Parser(toks, depth)
        key = name or out
        depth[key] = p.expr()
        ops += p.ops
        names = [t for t in toks if t in depth and t != key]
        pred[key] = max(names, key=lambda t: depth[t]) if names else None
    outs = [k for k in depth if k.startswith('out')]
    if not outs:
        sys.exit('critical_path.py: no output assignments parsed')
    last = max(outs, key=lambda k: depth[k])
    print(f'{sys.argv[2]}: {ops} operations, critical path {depth[last]} cycles '
          f'(to {last}); operations / 4 = {ops / 4:.0f}')
    if '--chain' in sys.argv:
        chain, k = [], last
        while k:
            chain.append(f'{k}:{depth[k]}')
            k = pred.get(k)
        print(' -> '.join(reversed(chain)))


if __name__ == '__main__':
    main()
