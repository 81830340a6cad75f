"""Type stubs of the native module ``rot._rot`` (re-exported by ``rot``).

Conventions everywhere: **active** rotations (vectors turn, axes stay),
right-handed axes, column vectors ``v' = R v``; quaternions **scalar last**
``(x, y, z, w)`` unless ``scalar_first=True``; ``p * q`` applies ``q`` first
(scipy's order, the matrix product ``P Q``). Angles in radians unless
``degrees=True``. Arrays are float64 unless stated.
"""

from typing import Any, Iterable, Literal, Optional, Sequence, Tuple, Union, overload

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

    Differences from scipy, all documented where they arise: stacks are
    1-D (no N-d ``shape``); ``random`` draws from the same Generator but
    with Shoemake's method, so a seed gives other rotations than scipy's;
    ``from_matrix`` stores the canonical quaternion (w ≥ 0); ``==`` compares
    rotations to rounding; gimbal lock is reported only at rounding level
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
        second orthogonal to the first and third). ``order`` as scipy."""
    @staticmethod
    def identity(num: Optional[int] = None) -> "Rotation":
        """The identity (``num=None``), or a stack of ``num`` identities."""
    @staticmethod
    def random(num: Optional[int] = None, rng: Any = None, *, random_state: Any = None) -> "Rotation":
        """Uniform (Haar) random rotation(s). ``rng``: a numpy Generator, a
        seed or None. Three uniforms per rotation from ``rng``, mapped by
        Shoemake's method (rotcore)."""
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
        """One stack from single rotations and stacks."""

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
        """Angles about three ``axes`` with scipy's choice of solution and
        lock convention; ``return_lock`` as ``as_euler``."""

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
        """Rotation angle(s) in [0, π]: a float or ``(N,)``."""
    def approx_equal(self, other: "Rotation", atol: Optional[float] = None, degrees: bool = False) -> Any:
        """Same rotation within ``atol`` (default 1e-8 rad)."""
    def mean(self, weights: Optional[ArrayLike] = None) -> "Rotation":
        """Chordal L2 mean (scipy's); a non-unique mean is a ``ValueError``."""
    def __mul__(self, other: "Rotation") -> "Rotation":
        """``p * q``: ``q`` first, then ``p``; stacks broadcast."""
    def __pow__(self, n: float, modulus: None = None) -> "Rotation":
        """``n`` times the angle about the same axis (shortest arc)."""
    def __eq__(self, other: object) -> Any:
        """Equal to rounding (4 ε on the quaternion, up to sign), element-wise."""
    def __ne__(self, other: object) -> Any: ...
    def __len__(self) -> int:
        """Stack length (``TypeError`` for a single rotation)."""
    def __getitem__(self, index: Any) -> "Rotation":
        """int → single; slice, int array or bool mask → stack."""
    def __setitem__(self, index: Any, value: "Rotation") -> None: ...
    def __reduce__(self) -> Any:
        """Pickles as the ``(N, 4)`` quaternions (32 bytes a rotation)."""
    @property
    def single(self) -> bool:
        """True for a single rotation."""
    @property
    def shape(self) -> Tuple[int, ...]:
        """``()`` or ``(N,)``."""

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
    moving: ArrayLike, fixed: ArrayLike, weights: Optional[ArrayLike] = None, *, device: str = "auto"
) -> Tuple[Rotation, F64, float]:
    """Least-squares rigid fit of ``(N, 3)`` ``moving`` onto ``fixed``:
    ``(rotation, translation, rmsd)`` with ``R·moving + t ≈ fixed`` (rotcore's
    QCP superposition in f64; best proper rotation). One pair runs on the CPU
    on every ``device``."""

def align(
    frames: Coords, reference: Union[int, ArrayLike] = 0, weights: Optional[ArrayLike] = None, *, device: str = "auto"
) -> Tuple[Coords, F64]:
    """Superpose every frame of ``(F, N, 3)`` on ``reference`` (a frame index
    or an ``(N, 3)`` array): ``(aligned_frames, rmsds)``, aligned in the
    input's dtype, frames in parallel. ``device``: ``"auto"`` (a hardware
    GPU for unweighted float32 trajectories, the CPU otherwise), ``"cpu"``,
    ``"gpu"``."""

def rmsd(
    frames: Coords, reference: Union[int, ArrayLike] = 0, weights: Optional[ArrayLike] = None, *, device: str = "auto"
) -> F64:
    """The ``(F,)`` RMSDs of every frame of ``(F, N, 3)`` to ``reference``
    after the best superposition, no coordinates moved (``mdtraj.rmsd``)."""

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
