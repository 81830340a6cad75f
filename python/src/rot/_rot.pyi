"""Type stubs of the native module ``rot._rot`` (re-exported by ``rot``).

Conventions everywhere: **active** rotations (vectors turn, axes stay),
right-handed axes, column vectors ``v' = R v``; quaternions **scalar last**
``(x, y, z, w)`` unless ``scalar_first=True``; ``p * q`` applies ``q`` first
(scipy's order, the matrix product ``P Q``). Angles in radians unless
``degrees=True``. Arrays are float64 unless stated.
"""

import os
from typing import Any, Iterable, Iterator, Literal, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
F64 = npt.NDArray[np.float64]
Coords = Union[npt.NDArray[np.float32], npt.NDArray[np.float64]]

class Rotation:
    """A rotation, or a stack of N rotations — a stand-in for
    ``scipy.spatial.transform.Rotation`` (scipy 1.17 names, arguments and
    conventions), held as rotcore unit quaternions and vectorised in Rust.

    Build one with a ``from_*`` constructor, ``identity`` or ``random``
    (``Rotation(quat)`` is ``from_quat``).
    A *single* rotation comes from 1-D input (``(4,)`` quaternion, ``(3, 3)``
    matrix, ...); a *stack* from 2-D input, even of length 1.

    Stacks are N-d (``shape``), combined by numpy's broadcasting, as
    scipy 1.17. Differences from scipy, all documented where they arise: ``random`` draws one seed from the same Generator
    and samples in Rust (Marsaglia's method), so a seed gives other rotations than scipy's;
    ``from_matrix`` stores the canonical quaternion (w ≥ 0); gimbal lock is reported only at rounding level
    (scipy: within 1e-7 rad), and can be returned as a value.
    """

    def __init__(self, quat: ArrayLike, normalize: bool = True, copy: bool = True, *, scalar_first: bool = False) -> None:
        """scipy's constructor: ``Rotation(quat)`` is ``from_quat(quat)``."""

    # ---- constructors (scipy) --------------------------------------------
    @staticmethod
    def from_quat(quat: ArrayLike, *, scalar_first: bool = False) -> "Rotation":
        """From quaternions ``(4,)`` or ``(N, 4)``, scalar last ``(x, y, z, w)``
        unless ``scalar_first``. Each is normalised (as scipy); zero-norm or
        non-finite input is a ``ValueError`` naming the row. The sign is kept."""
    @staticmethod
    def from_matrix(matrix: ArrayLike, *, assume_valid: bool = False) -> "Rotation":
        """From rotation matrices ``(3, 3)`` or ``(N, 3, 3)``. A matrix that is
        not orthogonal (``M Mᵀ ≠ I`` beyond 1e-12) is replaced by the nearest
        rotation (scipy's ``U Vᵀ``); det ≤ 0 is a ``ValueError``."""
    @staticmethod
    def from_rotvec(rotvec: ArrayLike, degrees: bool = False) -> "Rotation":
        """From rotation vectors ``θ·axis``, ``(3,)`` or ``(N, 3)``."""
    @staticmethod
    def from_mrp(mrp: ArrayLike) -> "Rotation":
        """From modified Rodrigues parameters ``axis·tan(θ/4)``, ``(3,)`` or ``(N, 3)``."""
    @staticmethod
    def from_euler(seq: str, angles: Union[float, ArrayLike], degrees: bool = False) -> "Rotation":
        """From Euler angles.

        ``seq``: 1–3 letters of x/y/z; **lower case = extrinsic** (fixed
        axes, applied in the order listed), **upper case = intrinsic**
        (moving axes); no mixing; consecutive letters differ. ``"XYZ"`` with
        ``(a, b, c)`` equals ``"zyx"`` with ``(c, b, a)``: ``R = Rx(a) Ry(b) Rz(c)``.
        ``angles``: ``(len(seq),)`` single, ``(N, len(seq))`` stack, or a
        float for one letter. Active, right-handed, scalar-last quaternions.

        >>> Rotation.from_euler("zyz", [30, 45, 60], degrees=True).as_quat()
        array([-0.09904576,  0.36964381,  0.65328148,  0.65328148])
        """
    @staticmethod
    def from_davenport(
        axes: ArrayLike, order: Literal["e", "extrinsic", "i", "intrinsic"], angles: Union[float, ArrayLike], degrees: bool = False
    ) -> "Rotation":
        """From angles about 1–3 arbitrary ``axes`` (rows, normalised; the
        second orthogonal to the first and third), ``(k, 3)`` or a set per
        rotation ``(..., k, 3)`` (broadcast). ``order`` as scipy."""
    @staticmethod
    def identity(num: Optional[int] = None, *, shape: Union[int, Tuple[int, ...], None] = None) -> "Rotation":
        """The identity (``num=None``), or a stack of ``num`` (or ``shape``) identities."""
    @staticmethod
    def random(
        num: Optional[int] = None, rng: Any = None, *, shape: Union[int, Tuple[int, ...], None] = None, random_state: Any = None
    ) -> "Rotation":
        """Uniform (Haar) random rotation(s). ``rng``: a numpy Generator, a
        seed or None. One 64-bit seed is drawn from ``rng``; xoshiro256++
        streams (one per 16384 rotations, the same on any number of cores)
        feed Marsaglia's sampler of the unit 3-sphere."""
    @staticmethod
    def align_vectors(
        a: ArrayLike, b: ArrayLike, weights: Optional[ArrayLike] = None, return_sensitivity: bool = False
    ) -> Union[Tuple["Rotation", float], Tuple["Rotation", float, F64]]:
        """The rotation ``C`` minimising ``½ Σ wᵢ ‖aᵢ − C bᵢ‖²`` (vectors as
        given), its ``rssd``, and optionally scipy's sensitivity matrix. One
        weight may be ``inf`` (aligned exactly); a single pair gives the
        shortest arc."""
    @staticmethod
    def concatenate(rotations: Union["Rotation", Iterable["Rotation"]]) -> "Rotation":
        """One stack from single rotations and stacks, along the first axis
        (a lone ``Rotation`` is copied, shape kept)."""
    @staticmethod
    def from_scipy(rotation: Any) -> "Rotation":
        """From a ``scipy.spatial.transform.Rotation``, bit for bit."""
    def to_scipy(self) -> Any:
        """As a ``scipy.spatial.transform.Rotation``, bit for bit."""

    @staticmethod
    def create_group(group: str, axis: str = "Z") -> "Rotation":
        """scipy's rotation groups: ``"I"``, ``"O"``, ``"T"``, ``"Cn"``, ``"Dn"``
        (the n-fold axis ``axis``)."""
    def reduce(self, left: Any = None, right: Any = None, return_indices: bool = False) -> Any:
        """The smallest-angle ``l * p * r`` over the groups ``left`` and
        ``right``; with ``return_indices`` also the indices (arrays, of
        shape ``(1,)`` for a single rotation, as scipy's; None for a
        missing side)."""

    # ---- constructors scipy lacks ------------------------------------------
    @staticmethod
    def from_gibbs(gibbs: ArrayLike) -> "Rotation":
        """From rotation (Gibbs) vectors ``axis·tan(θ/2)`` (ITC B §3.3.1.2),
        ``(3,)`` or ``(N, 3)``."""
    @staticmethod
    def from_axis_angle(axis: ArrayLike, angle: Union[float, ArrayLike], degrees: bool = False) -> "Rotation":
        """From axes ``(3,)``/``(N, 3)`` (normalised) and angles (float or
        ``(N,)``), right-hand rule; broadcast."""
    @staticmethod
    def from_diffractometer(angles: ArrayLike, degrees: bool = False) -> "Rotation":
        """From four-circle angles ``(ω, χ, φ)``, ``(3,)`` or ``(N, 3)``:
        ``R = Rz(−ω) Ry(χ) Rz(−φ)`` (φ applied first)."""

    # ---- conversions (scipy) -----------------------------------------------
    def as_quat(self, canonical: bool = False, *, scalar_first: bool = False) -> F64:
        """Quaternions ``(4,)``/``(N, 4)``; ``canonical`` picks w ≥ 0 (for
        w = 0 the first non-zero component positive)."""
    def as_matrix(self) -> F64:
        """Rotation matrices ``(3, 3)``/``(N, 3, 3)``."""
    def as_rotvec(self, degrees: bool = False) -> F64:
        """Rotation vectors with θ in [0, π]."""
    def as_mrp(self) -> F64:
        """Modified Rodrigues parameters, norm ≤ 1."""
    @overload
    def as_euler(self, seq: str, degrees: bool = False, *, suppress_warnings: bool = False, return_lock: Literal[False] = False) -> F64: ...
    @overload
    def as_euler(self, seq: str, degrees: bool = False, *, suppress_warnings: bool = False, return_lock: Literal[True]) -> Tuple[F64, Any]: ...
    def as_euler(self, seq: str, degrees: bool = False, *, suppress_warnings: bool = False, return_lock: bool = False) -> Any:
        """Euler angles for a three-letter ``seq`` (rules as ``from_euler``).
        First and third angles in [−π, π]; the middle in [−π/2, π/2]
        (Tait–Bryan) or [0, π] (proper Euler). At gimbal lock the third angle
        is 0 and the first carries the determinate sum/difference; scipy's
        ``UserWarning`` is raised — or, with ``return_lock=True``, no warning
        and ``(angles, locked)`` is returned (``locked``: bool or bool array)."""
    def as_davenport(
        self, axes: ArrayLike, order: str, degrees: bool = False, *, suppress_warnings: bool = False, return_lock: bool = False
    ) -> Any:
        """Angles about three ``axes`` (``(3, 3)`` or a set per rotation
        ``(..., 3, 3)``, broadcast) with scipy's choice of solution and lock
        convention; ``return_lock`` as ``as_euler``."""

    # ---- conversions scipy lacks -------------------------------------------
    def as_gibbs(self) -> F64:
        """Rotation (Gibbs) vectors; a half-turn has none (``ValueError``)."""
    def as_axis_angle(self, degrees: bool = False) -> Tuple[F64, Any]:
        """``(axis, angle)``: unit axes and angles in [0, π]."""
    def as_diffractometer(self, degrees: bool = False, *, return_lock: bool = False) -> Any:
        """``(ω, χ, φ)`` with χ in [0, π]; at χ = 0 or π, φ = 0."""
    def as_pqr(self) -> Tuple[F64, F64]:
        """``(pqr, signs)``: the matrix diagonal ``(p, q, r)`` and the ±1
        signs of ``(P, Q, R, S)`` (S ≥ 0) that fix the rotation."""
    def as_diamond_s(self) -> F64:
        """Diamond's S matrices ``(4, 4)``/``(N, 4, 4)``: orthogonal, det −1,
        ``S @ S = diag(R, 1)``."""
    def as_diamond_t(self) -> F64:
        """Diamond's T matrices: orthogonal, det +1, ``T(q) p = q·p``."""

    # ---- operations --------------------------------------------------------
    def apply(self, vectors: ArrayLike, inverse: bool = False) -> F64:
        """Rotates ``(3,)``/``(N, 3)`` vectors (broadcast as scipy)."""
    def inv(self) -> "Rotation":
        """The inverse rotation(s)."""
    def magnitude(self) -> Any:
        """Rotation angle(s) in [0, π]: an ``np.float64`` or ``(N,)``."""
    def approx_equal(self, other: "Rotation", atol: Optional[float] = None, degrees: bool = False) -> Any:
        """Same rotation within ``atol`` (default 1e-8 rad)."""
    def mean(self, weights: Optional[ArrayLike] = None, axis: Union[int, Tuple[int, ...], None] = None) -> "Rotation":
        """Chordal L2 mean (scipy's) over ``axis`` (None: all); a non-unique
        mean is a ``ValueError``."""
    def __mul__(self, other: "Rotation") -> "Rotation":
        """``p * q``: ``q`` first, then ``p``; stacks broadcast."""
    def __rmul__(self, other: Any) -> "Rotation":
        """``scipy_p * q``: ``q`` first, then scipy's ``p``, as a rot Rotation."""
    def __pow__(self, n: float, modulus: None = None) -> "Rotation":
        """``n`` times the angle about the same axis (shortest arc)."""
    def __bool__(self) -> bool:
        """Always ``True`` (scipy's), for stacks too, even empty ones."""
    def __iter__(self) -> Iterator["Rotation"]:
        """The rotations along the first axis (``TypeError`` for a single one)."""
    def __len__(self) -> int:
        """Stack length (``TypeError`` for a single rotation)."""
    def __getitem__(self, index: Any) -> "Rotation":
        """numpy's indexing: an int on a 1-D stack → single; slices, int
        arrays, bool masks, ``None`` → stacks."""
    def __setitem__(self, index: Any, value: "Rotation") -> None:
        """Replaces rotations at ``index`` (``value`` broadcast; may be ``self``)."""
    def __reduce__(self) -> Any:
        """Pickles as the ``(N, 4)`` quaternions (32 bytes a rotation)."""
    @property
    def single(self) -> bool:
        """True for a single rotation."""
    @property
    def shape(self) -> Tuple[int, ...]:
        """``()`` for a single rotation, else the stack's shape."""

class RigidTransform:
    """A rigid transform ``x ↦ R x + t`` or an N-d stack — a stand-in for
    ``scipy.spatial.transform.RigidTransform``; ``a * b`` applies ``b`` first."""

    @staticmethod
    def from_matrix(matrix: ArrayLike) -> "RigidTransform":
        """From ``(..., 4, 4)`` homogeneous matrices (last row ``[0, 0, 0, 1]``)."""
    @staticmethod
    def from_rotation(rotation: Any) -> "RigidTransform":
        """A pure rotation (rot's or scipy's ``Rotation``)."""
    @staticmethod
    def from_translation(translation: ArrayLike) -> "RigidTransform":
        """A pure translation ``(..., 3)``."""
    @staticmethod
    def from_components(translation: ArrayLike, rotation: Any) -> "RigidTransform":
        """``R x + t`` from ``translation`` and ``rotation`` (broadcast)."""
    @staticmethod
    def from_exp_coords(exp_coords: ArrayLike) -> "RigidTransform":
        """From exponential coordinates ``(..., 6)`` (rotation vector first)."""
    @staticmethod
    def from_dual_quat(dual_quat: ArrayLike, *, scalar_first: bool = False) -> "RigidTransform":
        """From unit dual quaternions ``(..., 8)`` (real part first)."""
    @staticmethod
    def identity(num: Optional[int] = None, *, shape: Union[int, Tuple[int, ...], None] = None) -> "RigidTransform":
        """The identity, or a stack of ``num`` (or ``shape``)."""
    @staticmethod
    def concatenate(transforms: Any) -> "RigidTransform":
        """One stack along the first axis."""
    def as_matrix(self) -> F64:
        """``(..., 4, 4)`` homogeneous matrices."""
    def as_components(self) -> Tuple[F64, Rotation]:
        """``(translation, rotation)``."""
    def as_exp_coords(self) -> F64:
        """Exponential coordinates ``(..., 6)``."""
    def as_dual_quat(self, *, scalar_first: bool = False) -> F64:
        """Unit dual quaternions ``(..., 8)`` (scipy's sign)."""
    def apply(self, vector: ArrayLike, inverse: bool = False) -> F64:
        """``R x + t`` (broadcast); ``inverse`` applies the inverse."""
    def inv(self) -> "RigidTransform":
        """The inverse transform(s)."""
    def mean(self, weights: Optional[ArrayLike] = None, axis: Union[int, Tuple[int, ...], None] = None) -> "RigidTransform":
        """Chordal mean of the rotations, mean of the translations."""
    def __mul__(self, other: "RigidTransform") -> "RigidTransform":
        """``a * b``: ``b`` first."""
    def __rmul__(self, other: Any) -> "RigidTransform":
        """``scipy_a * b``: ``b`` first, then scipy's ``a``, as a rot RigidTransform."""
    def __pow__(self, n: float, modulus: None = None) -> "RigidTransform":
        """``n`` times along the screw motion."""
    def __bool__(self) -> bool:
        """Always ``True``."""
    def __len__(self) -> int:
        """Length of the first axis."""
    def __iter__(self) -> Iterator["RigidTransform"]:
        """The transforms along the first axis."""
    def __getitem__(self, index: Any) -> "RigidTransform":
        """numpy's indexing."""
    def __setitem__(self, index: Any, value: "RigidTransform") -> None:
        """Replaces transforms at ``index``."""
    def __reduce__(self) -> Any:
        """Pickles exactly (translations and quaternions)."""
    @property
    def rotation(self) -> Rotation:
        """The rotation part."""
    @property
    def translation(self) -> F64:
        """The translation part ``(..., 3)``."""
    @property
    def single(self) -> bool:
        """True for a single transform."""
    @property
    def shape(self) -> Tuple[int, ...]:
        """The stack's shape (``()`` single)."""

class Slerp:
    """scipy's ``Slerp``: piecewise shortest-arc interpolation."""

    def __init__(self, times: ArrayLike, rotations: Any) -> None:
        """Keyframe ``times`` (1-D, increasing) and as many ``rotations``."""
    def __call__(self, times: ArrayLike) -> Rotation:
        """The rotations at ``times`` (shape of ``times``)."""
    @property
    def times(self) -> F64:
        """The keyframe times."""
    @property
    def rotations(self) -> Rotation:
        """The keyframe rotations."""

class RotationSpline:
    """A C² rotation spline through keyframes: scipy's (its end
    conditions, chord rates at both ends, and its 10-pass rate solve), so
    the values match scipy's to rounding; rates and accelerations in the
    body frame, as scipy's."""

    def __init__(self, times: ArrayLike, rotations: Any) -> None:
        """Keyframe ``times`` (1-D, increasing) and as many ``rotations``."""
    def __call__(self, times: ArrayLike, order: int = 0) -> Any:
        """Rotations (0), body-frame angular rates (1) or accelerations (2)
        at ``times`` (within the keyframe times)."""
    @property
    def times(self) -> F64:
        """The keyframe times."""
    @property
    def rotations(self) -> Rotation:
        """The keyframe rotations."""

def transform(
    points: Coords,
    rotation: Any,
    translation: Optional[ArrayLike] = None,
    *,
    out: Optional[Coords] = None,
    device: Literal["auto", "cpu", "gpu"] = "auto",
) -> Coords:
    """``R·p + t`` for every point of ``(N, 3)`` or ``(F, N, 3)`` float32 /
    float64 coordinates (one rotation/translation, or one per frame).

    C-contiguous float32/float64 input is read in place, zero-copy; the
    result is written straight into ``out`` (same shape and dtype,
    C-contiguous; ``out=points`` works in place) or a new array. Other input
    (non-contiguous, other dtypes) is converted once (other dtypes to
    float64). The GIL is released while it runs. ``rotation``: a
    ``rot.Rotation`` (or anything with scipy's ``as_quat``).
    ``device``: ``"cpu"`` (rotgpu's SIMD path on all cores), ``"gpu"``
    (wgpu, any adapter; f64 in f64 on devices with SHADER_F64), ``"auto"``
    (rotgpu's choice: a one-pass transform of host memory is bound by the
    host-device link, so it stays on the CPU; a software rasteriser such as
    lavapipe is never preferred). ``align``/``rmsd_matrix`` on float32 use
    a hardware GPU under ``auto`` when one is present."""

def superpose(
    moving: ArrayLike,
    fixed: ArrayLike,
    weights: Optional[ArrayLike] = None,
    *,
    device: str = "auto",
    allow_degenerate: bool = False,
) -> Tuple[Rotation, F64, float]:
    """Least-squares rigid fit of ``(N, 3)`` ``moving`` onto ``fixed``:
    ``(rotation, translation, rmsd)`` with ``R·moving + t ≈ fixed`` (rotcore's
    QCP superposition in f64; best proper rotation). One pair runs on the CPU
    on every ``device``. Fewer than 3 points of non-zero weight, or points on
    one line, are a ``ValueError`` (the rotation would be arbitrary) unless
    ``allow_degenerate``."""

def align(
    frames: Coords,
    reference: Union[int, ArrayLike] = 0,
    weights: Optional[ArrayLike] = None,
    *,
    device: str = "auto",
    allow_degenerate: bool = False,
) -> Tuple[Coords, F64]:
    """Superpose every frame of ``(F, N, 3)`` on ``reference`` (a frame index
    or an ``(N, 3)`` array): ``(aligned_frames, rmsds)``, aligned in the
    input's dtype, frames in parallel. ``device``: ``"auto"`` (a hardware
    GPU for unweighted float32 trajectories, the CPU otherwise), ``"cpu"``,
    ``"gpu"``. A reference that determines no rotation (fewer than 3
    weighted points, or collinear) is a ``ValueError`` unless
    ``allow_degenerate``, as in :func:`superpose`."""

def rmsd(
    frames: Coords,
    reference: Union[int, ArrayLike] = 0,
    weights: Optional[ArrayLike] = None,
    *,
    device: str = "auto",
    allow_degenerate: bool = False,
) -> F64:
    """The ``(F,)`` RMSDs of every frame of ``(F, N, 3)`` to ``reference``
    after the best superposition, no coordinates moved (``mdtraj.rmsd``);
    on the CPU exactly 0 for a frame equal to the reference bit for bit
    (as frame ``reference`` is); ``allow_degenerate`` as for :func:`align`."""

def rmsd_matrix(frames: Coords, weights: Optional[ArrayLike] = None, *, device: str = "auto") -> F64:
    """The ``(F, F)`` symmetric matrix of RMSDs after optimal superposition
    of every pair of frames."""

def compose_gibbs(r1: ArrayLike, r2: ArrayLike) -> F64:
    """Gibbs composition, ``r1`` first: ``(r1 + r2 + r2 × r1)/(1 − r2·r1)``;
    a half-turn result is a ``ValueError``."""

def factorize(rotation: Rotation, axes: ArrayLike, degrees: bool = False, *, return_lock: bool = False) -> Any:
    """See :func:`rot.goniometer.factorize`: every angle triple (rows,
    ``(k, 3)``, k = 1 or 2) about ``axes`` (rows in the order applied); a
    list of such arrays for a stack; ``ValueError`` when unreachable."""

def kappa_axes(alpha: float, degrees: bool = True) -> F64:
    """Axes ``(φ, κ, ω)`` of a kappa goniometer of tilt ``alpha``."""

# ---- crystallographic symmetry (rotcore's exact operators) ---------------
I64 = npt.NDArray[np.int64]

class SymOp:
    """A symmetry operator ``x' = R x + t`` on fractional coordinates, exact
    (integer ``R`` of det ±1 and finite order, ``t`` in multiples of 1/24).

    ``SymOp("-y,x-y,z+1/3")`` reads an xyz triplet, a ``(R|t)`` pair or a
    12/16-number Seitz matrix (``ValueError`` otherwise). ``a * b`` applies
    ``b`` first (the Seitz product, not reduced modulo the lattice);
    ``==``/``hash`` compare ``R`` and ``t`` exactly."""

    def __init__(self, text: str) -> None: ...
    @property
    def rotation(self) -> I64:
        """``R``, int64 ``(3, 3)``."""
    @property
    def translation(self) -> F64:
        """``t``, float64 ``(3,)`` (fractions of the cell edges)."""
    def triplet(self) -> str:
        """The normalised xyz triplet, e.g. ``-y,x-y,z+1/3``."""
    def seitz(self) -> F64:
        """The 4×4 Seitz matrix ``[[R, t], [0, 0, 0, 1]]``, as ``gemmi.Op.seitz()``."""
    def classify(self) -> dict:
        """The fields of ``rot symop --json``: ``triplet``, ``rotation``,
        ``translation``, ``type``, ``axis``, ``sense``, ``intrinsic``,
        ``location``, ``symbol`` (translations as floats)."""
    def inv(self) -> "SymOp":
        """The inverse."""
    def reduced(self) -> "SymOp":
        """The translation reduced to [0, 1)."""
    def equals_mod_lattice(self, other: "SymOp") -> bool:
        """Equality modulo lattice translations."""
    def __mul__(self, other: "SymOp") -> "SymOp": ...
    def __pow__(self, k: int, modulo: None = None) -> "SymOp": ...
    def __eq__(self, other: object) -> bool: ...
    def __hash__(self) -> int: ...

def space_group(symbol: str) -> list[SymOp]:
    """Every operator (modulo lattice translations, centring included,
    identity first) of a space group given by H-M symbol (full or short,
    ``:1``/``:2``, ``:H``/``:R``), Hall symbol (``Hall:`` forces it) or
    number. A bare symbol means gemmi's and cctbx's setting: origin choice 1,
    hexagonal axes. ``ValueError`` for an unknown symbol."""

class UnitCell:
    """A unit cell ``(a, b, c, alpha, beta, gamma)`` (Å, degrees), PDB
    orthogonalisation: ``a`` along X, ``b`` in XY, ``c*`` along Z."""

    def __init__(self, a: float, b: float, c: float, alpha: float, beta: float, gamma: float) -> None: ...
    @property
    def parameters(self) -> Tuple[float, float, float, float, float, float]: ...
    @property
    def volume(self) -> float: ...
    @property
    def orthogonalization_matrix(self) -> F64:
        """``O`` (3×3): fractional → Cartesian."""
    @property
    def fractionalization_matrix(self) -> F64:
        """``O⁻¹`` (3×3): Cartesian → fractional."""
    def fractionalize(self, xyz: ArrayLike) -> F64:
        """Cartesian → fractional, ``(N, 3)`` or ``(3,)``."""
    def orthogonalize(self, frac: ArrayLike) -> F64:
        """Fractional → Cartesian, ``(N, 3)`` or ``(3,)``."""
    def cartesian(self, op: SymOp) -> RigidTransform:
        """``x ↦ O R O⁻¹ x + O t`` as a ``RigidTransform``; ``ValueError``
        for an improper ``op`` (use ``cartesian_matrix``) or one that is not
        a symmetry of this cell."""
    def cartesian_matrix(self, op: SymOp) -> F64:
        """``(O R O⁻¹, O t)`` as a 4×4 float64 matrix (any ``op``, improper
        included); ``ValueError`` if ``op`` is not a symmetry of this cell."""
def read_xtc(path: Union[str, "os.PathLike[str]"], start: Optional[int] = None, stop: Optional[int] = None, step: Optional[int] = None) -> Tuple[npt.NDArray[np.float32], F64]:
    """Frames ``range(start, stop, step)`` (frame numbers from 0; ``stop``
    past the end reads to the end) of the GROMACS XTC file ``path``:
    ``(frames, times)``, frames ``(F, N, 3)`` float32 in Å, times ``(F,)``
    in ps. A truncated or damaged file or a NaN is a ``ValueError`` naming
    the frame (never a shorter array); a missing file an ``OSError``."""

def write_xtc(path: Union[str, "os.PathLike[str]"], frames: ArrayLike, times: Optional[ArrayLike] = None) -> None:
    """Writes ``frames`` ``(F, N, 3)`` in Å (converted to float32) as an XTC
    file at GROMACS' precision 0.001 nm, frame ``i`` at ``times[i]`` ps
    (default ``i``) and step ``i``. Nothing is left at ``path`` on error."""

def read_dcd(path: Union[str, "os.PathLike[str]"], start: Optional[int] = None, stop: Optional[int] = None, step: Optional[int] = None) -> Tuple[npt.NDArray[np.float32], F64]:
    """As :func:`read_xtc` for a CHARMM, NAMD or LAMMPS DCD file (either byte
    order; times in ps from the header's AKMA, or fs for LAMMPS)."""

def write_dcd(path: Union[str, "os.PathLike[str]"], frames: ArrayLike, times: Optional[ArrayLike] = None) -> None:
    """As :func:`write_xtc` for a DCD file (CHARMM/NAMD layout, exact
    float32 positions); the times must be evenly spaced, as DCD stores
    them."""

def read_trr(path: Union[str, "os.PathLike[str]"], start: Optional[int] = None, stop: Optional[int] = None, step: Optional[int] = None) -> Tuple[npt.NDArray[np.float32], F64]:
    """As :func:`read_xtc` for a GROMACS TRR file (single or double
    precision, read as float32 Å; velocities and forces are skipped; a
    frame without positions is a ``ValueError`` naming it)."""

def write_trr(path: Union[str, "os.PathLike[str]"], frames: ArrayLike, times: Optional[ArrayLike] = None) -> None:
    """As :func:`write_xtc` for a TRR file (single precision, positions in
    nm as float32, so within about an ulp of the Å given; box, no
    velocities or forces)."""
