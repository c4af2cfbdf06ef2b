"""An independent float64 Fuzzy Q-learning, written from the paper's equations, as a test oracle.

It shares no code with ``core/src/fql.c``: membership triangles, product t-norm, per-rule
epsilon-greedy, global action, ``Q(x, A)``, ``V(x')``, TD error and the per-rule update of
docs/algorithms.md, in NumPy float64. To reproduce the C learner's exploration decisions it
replays the documented draw protocol (``cfql/fql.h``): Marsaglia's xorshift32 (13, 17, 5),
one draw per firing rule in increasing rule index, exploring when the draw is below
``floor(float32(epsilon) * 2**32)``, the random action from the draw's top two bits with 3
rejected.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

MASK32 = 0xFFFFFFFF


@dataclass
class XorShift32:
    """Marsaglia's xorshift32 with the core's seeding (0 maps to 0x9E3779B9)."""

    state: int

    def __post_init__(self) -> None:
        self.state = self.state & MASK32 or 0x9E3779B9

    def next(self) -> int:
        x = self.state
        x ^= (x << 13) & MASK32
        x ^= x >> 17
        x ^= (x << 5) & MASK32
        self.state = x
        return x

    def action(self) -> int:
        while True:
            v = self.next() >> 30
            if v < 3:
                return v


@dataclass
class OracleFQL:
    """Float64 FQL: 2 inputs x 3 triangles, 9 rules, 3 actions per rule.

    Attributes:
        beta: Learning rate. gamma: Discount. epsilon: Per-rule exploration probability.
        mf_medium: IR value where "medium" peaks. mf_near: IR value from which "near" is 1.
        actions: (3, 2) wheel speeds (left, right) of turn left, forward, turn right.
        seed: PRNG seed.
    """

    beta: float = 0.125
    gamma: float = 0.875
    epsilon: float = 0.05
    mf_medium: float = 128.0
    mf_near: float = 384.0
    actions: np.ndarray = field(default_factory=lambda: np.array([[-50, 50], [50, 50], [50, -50]]))
    seed: int = 1
    q: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.q = np.zeros((9, 3))
        self.rng = XorShift32(self.seed)
        self.threshold = int(np.float32(self.epsilon) * np.float32(2**32))
        if self.epsilon >= 1.0:
            self.threshold = MASK32
        self.last: tuple[np.ndarray, np.ndarray, float] | None = None

    def membership(self, ir: float) -> np.ndarray:
        """(far, medium, near) triangles of Fig. 6."""
        m, n = self.mf_medium, self.mf_near
        far = max(0.0, 1.0 - ir / m)
        near = min(1.0, max(0.0, (ir - m) / (n - m)))
        return np.array([far, 1.0 - far - near, near])

    def firing(self, ir0: float, ir1: float) -> np.ndarray:
        """phi_i = mu_a(ir0) mu_b(ir1) for rule i = 3a + b (Table 1); sums to 1."""
        return np.outer(self.membership(ir0), self.membership(ir1)).ravel()

    def greedy_choice(self) -> np.ndarray:
        return np.argmax(self.q, axis=1)  # First maximum: lowest index wins ties.

    def tie_break(self, q: np.ndarray) -> int:
        """A greedy action with ties broken at random, drawn as the C core does: one draw only
        when there is a tie (its top bit between two maxima, ``action()`` among three)."""
        ties = np.flatnonzero(q == q.max())
        if len(ties) == 2:
            return int(ties[self.next_bit()])
        if len(ties) == 3:
            return self.rng.action()
        return int(ties[0])

    def next_bit(self) -> int:
        return self.rng.next() >> 31

    def global_action(self, phi: np.ndarray, k: np.ndarray) -> np.ndarray:
        """A(x) = sum_i phi_i a[k_i], wheel speeds before rounding."""
        return phi @ self.actions[k].astype(float)

    def act(self, ir0: float, ir1: float) -> tuple[np.ndarray, np.ndarray]:
        """Returns (choices k_i, unrounded global action); remembers phi, k, Q(x, A)."""
        phi = self.firing(ir0, ir1)
        k = self.greedy_choice()
        for i in range(9):
            if phi[i] > 0.0:
                if self.rng.next() < self.threshold:
                    k[i] = self.rng.action()
                else:
                    k[i] = self.tie_break(self.q[i])
        q_a = float(phi @ self.q[np.arange(9), k])
        self.last = (phi, k, q_a)
        return k, self.global_action(phi, k)

    def value(self, ir0: float, ir1: float) -> float:
        """V(x) = sum_i phi_i max_k q[i][k]."""
        return float(self.firing(ir0, ir1) @ self.q.max(axis=1))

    def learn(self, reward: float, ir0: float, ir1: float) -> None:
        """e = r + gamma V(x') - Q(x, A); q[i][k_i] += beta e phi_i(x)."""
        if self.last is None:
            return
        phi, k, q_a = self.last
        e = reward + self.gamma * self.value(ir0, ir1) - q_a
        self.q[np.arange(9), k] += self.beta * e * phi
        self.last = None


def avoid_reward(ir0: int, ir1: int, far: int = 100) -> int:
    """The QL/FQL obstacle-avoidance reward: +1 / 0 / -1 (paper Section 4.2)."""
    return int(ir0 <= far) + int(ir1 <= far) - 1
