"""The environments' spaces: gymnasium.spaces.Box when Gymnasium is installed, else StandInBox.

StandInBox is the part of Gymnasium's Box that the environments and the checker use (low, high,
shape, dtype, seed(), sample(), contains(), is_bounded()), with Gymnasium's rules: a seed makes
sample() reproducible (NumPy's PCG64 generator from SeedSequence(seed), as gymnasium.utils.seeding),
sample() draws uniformly on bounded coordinates, exponentially on half-bounded ones and normally on
unbounded ones, and contains(x) needs x's shape, a dtype castable to the space's, and low <= x <= high.
"""
import numpy as np

try:  # Debian 12 has no Gymnasium; where it is installed, the real Box is used.
    from gymnasium.spaces import Box as _GymnasiumBox
except ImportError:  # pragma: no cover - depends on the machine
    _GymnasiumBox = None

GYMNASIUM = _GymnasiumBox is not None


def _seed_value(seed, what):
    if seed is None:
        return None
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"{what}: seed = {seed!r}: need None or an int >= 0")
    return int(seed)


class StandInBox:
    """A box in R^shape: low <= x <= high per coordinate (either may be -inf/inf), floating dtype."""

    def __init__(self, low, high, shape=None, dtype=np.float64, seed=None):
        self.dtype = np.dtype(dtype)
        if self.dtype.kind != "f":
            raise ValueError(f"Box: dtype = {self.dtype}: the stand-in Box takes floating dtypes only")
        if shape is None:
            shape = np.broadcast(np.asarray(low), np.asarray(high)).shape
        self.shape = tuple(int(s) for s in shape)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()
        if np.isnan(self.low).any() or np.isnan(self.high).any():
            raise ValueError("Box: low and high must not be NaN")
        if (self.low > self.high).any():
            k = np.unravel_index(np.argmax(self.low > self.high), self.shape)
            raise ValueError(f"Box: low{list(k)} = {self.low[k]} > high{list(k)} = {self.high[k]}: need low <= high")
        self._np_random = None
        if seed is not None:
            self.seed(seed)

    @property
    def np_random(self):
        """The generator sample() draws from (seeded from fresh entropy on first use without seed())."""
        if self._np_random is None:
            self.seed()
        return self._np_random

    def seed(self, seed=None):
        """Seed sample(): returns [the seed used] (Gymnasium's return value)."""
        seed = _seed_value(seed, "Box.seed")
        sequence = np.random.SeedSequence(seed)
        self._np_random = np.random.Generator(np.random.PCG64(sequence))
        return [sequence.entropy]

    def is_bounded(self, manner="both"):
        below, above = bool(np.isfinite(self.low).all()), bool(np.isfinite(self.high).all())
        if manner not in ("both", "below", "above"):
            raise ValueError(f"Box.is_bounded: manner = {manner!r}: need 'both', 'below' or 'above'")
        return {"both": below and above, "below": below, "above": above}[manner]

    def sample(self):
        """A random point of the box, in Gymnasium's order of draws (unbounded, below, above, bounded)."""
        rng = self.np_random
        below, above = np.isfinite(self.low), np.isfinite(self.high)
        x = np.empty(self.shape, dtype=np.float64)
        masks = (~below & ~above, below & ~above, ~below & above, below & above)
        x[masks[0]] = rng.normal(size=masks[0][masks[0]].shape)
        x[masks[1]] = rng.exponential(size=masks[1][masks[1]].shape) + self.low[masks[1]]
        x[masks[2]] = -rng.exponential(size=masks[2][masks[2]].shape) + self.high[masks[2]]
        x[masks[3]] = rng.uniform(low=self.low[masks[3]], high=self.high[masks[3]], size=masks[3][masks[3]].shape)
        return x.astype(self.dtype)

    def contains(self, x):
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (ValueError, TypeError):
                return False
        return bool(np.can_cast(x.dtype, self.dtype) and x.shape == self.shape
                    and np.all(x >= self.low) and np.all(x <= self.high))

    def __contains__(self, x):
        return self.contains(x)

    def __eq__(self, other):
        return (isinstance(other, StandInBox) and self.shape == other.shape and self.dtype == other.dtype
                and np.array_equal(self.low, other.low) and np.array_equal(self.high, other.high))

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


Box = _GymnasiumBox if GYMNASIUM else StandInBox


def batched(space, count):
    """The space of `count` stacked points of `space` (Gymnasium's batch_space for a Box)."""
    return Box(np.broadcast_to(space.low, (count,) + space.shape), np.broadcast_to(space.high, (count,) + space.shape),
               dtype=space.dtype)
