"""Synthetic face takes: a sentence spoken in five emotions, with the truth kept.

The built-in ICT face (:mod:`rtedit.face.ict`) is driven by ARKit-style
expression weights made from independent, seeded sources, and the 109
markers of :func:`rtedit.face.layout.default_layout` are sampled on the
deformed mesh at 120 fps, as a mocap session records them:

- speech: the sentence :data:`SENTENCE` as a sequence of visemes, each
  syllable one opening and closing of the jaw (a syllable rhythm of about 5
  Hz, 4.4 to 5.5 Hz by emotion), made of three signals: jaw opening, lip
  rounding (positive: funnel and pucker; negative: the mouth stretched
  wide) and lip closure (bilabials, the lower lip to the teeth);
- emotion: neutral, sad, angry, happy or surprised, each a fixed
  combination of shapes (:data:`EMOTION_SHAPES`) at a slowly varying
  intensity (zero for neutral);
- emphasis: brow raises on the sentence's stressed syllables (part of the
  brow motion belongs to speech, as the paper found);
- blinks: about 0.3 per second, each 150 ms (60 ms closing, 90 ms opening);
- a small rigid head motion (up to about 3.5 degrees about each axis and
  0.3 cm along it, below 0.6 Hz) about a pivot at the top of the neck.

The layout's stable markers ride on the skull (a capture puts them on bone
or a headband): they keep their rest places on the face and move with the
head only, so that the head's motion is what they measure. The ICT face's
brow and nose shapes would move the forehead and nose-bridge vertices they
sit on by up to 3.7 mm.

Each take of the same seed speaks the same sentence (the same visemes) with
its own timing: each emotion has its own tempo and every take its own
syllable jitter, blinks, intensity drift, head motion and noise, all drawn
from streams seeded by ``(seed, emotion)``. Units are the mesh's (cm).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtedit.errors import MotionError
from rtedit.motion.point_motion import PointMotion

FPS = 120.0
EMOTIONS = ("neutral", "sad", "angry", "happy", "surprised")
NOISE = 0.03  # cm: 0.3 mm, per coordinate (standard deviation)
DURATION = 5.0

SENTENCE = "Maybe we should move the blue boat before the storm, while the sea is calm."

# Viseme targets: (jaw opening, lip rounding (+ round, - spread), lip closure).
VISEMES = {
    "sil": (0.0, 0.0, 0.0),
    "PP": (0.04, 0.0, 1.0),    # p b m
    "FF": (0.04, -0.1, 0.5),   # f v
    "TH": (0.07, 0.0, 0.0),    # th
    "DD": (0.07, -0.1, 0.0),   # t d n l
    "SS": (0.03, -0.45, 0.0),  # s z
    "SH": (0.05, 0.55, 0.0),   # sh ch
    "kk": (0.09, 0.0, 0.0),    # k g
    "RR": (0.06, 0.4, 0.0),    # r
    "WW": (0.04, 0.9, 0.0),    # w
    "aa": (0.38, -0.1, 0.0),   # calm, while
    "E": (0.33, -0.4, 0.0),     # may
    "I": (0.28, -0.7, 0.0),     # be, we, sea
    "O": (0.35, 0.6, 0.0),     # boat, fore, storm
    "U": (0.28, 0.9, 0.0),     # move, blue, should
    "@": (0.3, 0.0, 0.0),     # the
}
VOWELS = frozenset({"aa", "E", "I", "O", "U", "@"})
# Syllables of SENTENCE: (visemes, stress) with stress 0 (none), 1 (stressed), 2 (stressed and emphasised
# by a brow raise); None is the comma's pause.
SYLLABLES = (
    (("PP", "E"), 1), (("PP", "I"), 0), (("WW", "I"), 0), (("SH", "U", "DD"), 0), (("PP", "U", "FF"), 2),
    (("TH", "@"), 0), (("PP", "DD", "U"), 1), (("PP", "O", "DD"), 2), (("PP", "I"), 0), (("FF", "O", "RR"), 1),
    (("TH", "@"), 0), (("SS", "DD", "O", "RR", "PP"), 2), None,
    (("WW", "aa", "I", "DD"), 1), (("TH", "@"), 0), (("SS", "I"), 1), (("I", "SS"), 0), (("kk", "aa", "PP"), 2),
)
SYLLABLE_PERIOD = 0.18   # s, an unstressed syllable at tempo 1
STRESS_LENGTHENING = 0.12
SYLLABLE_JITTER = 0.08   # log-normal sigma of each syllable's length
PAUSE = 0.25             # s, the comma
SENTENCE_GAP = 1.5       # s between repetitions when a take is longer than the sentence
COARTICULATION = 0.018   # s, Gaussian smoothing of the viseme targets
JAW_REST = 0.05          # jaw opening between the syllables of a phrase
TEMPO = {"neutral": 1.0, "sad": 1.12, "angry": 0.94, "happy": 0.97, "surprised": 1.04}  # syllable length factor

# Emotion shapes at intensity 1.
EMOTION_SHAPES = {
    "neutral": {},
    "sad": {"browInnerUp_L": 0.6, "browInnerUp_R": 0.6, "mouthFrown_L": 0.6, "mouthFrown_R": 0.6,
            "mouthShrugLower": 0.3, "eyeLookDown_L": 0.25, "eyeLookDown_R": 0.25, "mouthPress_L": 0.15,
            "mouthPress_R": 0.15},
    "angry": {"browDown_L": 0.8, "browDown_R": 0.8, "noseSneer_L": 0.45, "noseSneer_R": 0.45,
              "eyeSquint_L": 0.45, "eyeSquint_R": 0.45, "mouthPress_L": 0.35, "mouthPress_R": 0.35,
              "mouthUpperUp_L": 0.15, "mouthUpperUp_R": 0.15, "cheekSquint_L": 0.2, "cheekSquint_R": 0.2},
    "happy": {"mouthSmile_L": 0.65, "mouthSmile_R": 0.65, "cheekSquint_L": 0.45, "cheekSquint_R": 0.45,
              "cheekRaiser_L": 0.3, "cheekRaiser_R": 0.3, "eyeSquint_L": 0.25, "eyeSquint_R": 0.25,
              "mouthDimple_L": 0.15, "mouthDimple_R": 0.15},
    "surprised": {"browInnerUp_L": 0.6, "browInnerUp_R": 0.6, "browOuterUp_L": 0.75, "browOuterUp_R": 0.75,
                  "eyeWide_L": 0.6, "eyeWide_R": 0.6, "jawOpen": 0.08},
}
EMOTION_DRIFT = 0.15  # intensity varies within 1 +- this, slowly (below 0.4 Hz)
EMPHASIS_SHAPES = {"browInnerUp_L": 0.3, "browInnerUp_R": 0.3, "browOuterUp_L": 0.3, "browOuterUp_R": 0.3}
EMPHASIS_LENGTH = 0.35  # s, one brow raise
BLINK_CLOSING, BLINK_OPENING = 0.06, 0.09  # s: a blink lasts 150 ms
BLINK_INTERVAL = (2.4, 4.3)  # s, uniform: mean 3.35 s, 0.3 blinks per second
HEAD_PIVOT = np.array([0.0, -6.0, -1.0])  # cm: about the top of the neck
HEAD_ROTATION = np.radians(1.2)  # amplitude per sinusoid (three per axis)
HEAD_TRANSLATION = 0.1  # cm, amplitude per sinusoid

SPEECH_CHANNELS = ("jaw", "round", "close")
SOURCE_NAMES = {"speech": SPEECH_CHANNELS, "emotion": ("intensity",), "emphasis": ("brow_raise",),
                "blink": ("blink",), "head": ("rx", "ry", "rz", "tx", "ty", "tz")}
_STREAMS = {"timing": 0, "emotion": 1, "emphasis": 2, "blink": 3, "head": 4, "noise": 5}


def _rng(seed: int, emotion: str, stream: str) -> np.random.Generator:
    return np.random.default_rng([int(seed), EMOTIONS.index(emotion), _STREAMS[stream]])


def sentence_visemes() -> tuple:
    """The viseme codes of one sentence, in order (the comma's pause is ``sil``)."""
    out = []
    for syl in SYLLABLES:
        out.extend(("sil",) if syl is None else syl[0])
    return tuple(out)


def speak(n_frames: int, fps: float, tempo: float, rng: np.random.Generator, start: float):
    """The speech timing: visemes with their times and the stressed syllables.

    Returns
    -------
    visemes : list of (code, start_s, end_s)
    stresses : list of (vowel_onset_s, stress)
        One per stressed syllable (stress 1 or 2).
    syllables : list of ((start_s, end_s), jaw opening)
        The opening is the syllable's widest vowel's.
    """
    end_of_take = n_frames / fps
    visemes, stresses, syllables = [], [], []
    t = start
    while t < end_of_take:
        for syl in SYLLABLES:
            if syl is None:
                visemes.append(("sil", t, t + PAUSE))
                t += PAUSE
                continue
            codes, stress = syl
            length = SYLLABLE_PERIOD * tempo * (1 + STRESS_LENGTHENING * (stress > 0))
            length *= float(np.exp(rng.normal(0.0, SYLLABLE_JITTER)))
            share = np.array([2.0 if c in VOWELS else 1.0 for c in codes])
            bounds = t + length * np.concatenate([[0.0], np.cumsum(share) / share.sum()])
            for c, a, b in zip(codes, bounds[:-1], bounds[1:]):
                visemes.append((c, float(a), float(b)))
            if stress:
                onset = next(float(a) for c, a in zip(codes, bounds[:-1]) if c in VOWELS)
                stresses.append((onset, stress))
            syllables.append(((t, t + length), max(VISEMES[c][0] for c in codes)))
            t += length
        visemes.append(("sil", t, t + SENTENCE_GAP))
        t += SENTENCE_GAP
    return visemes, stresses, syllables


def speech_signals(visemes, syllables, n_frames: int, fps: float) -> np.ndarray:
    """Jaw, rounding and closure over time (n_frames, 3).

    The jaw opens once per syllable, an arc from :data:`JAW_REST` up to the
    syllable's widest vowel and back; rounding and closure hold each
    viseme's target over its span. All three are smoothed (coarticulation).
    """
    from scipy.ndimage import gaussian_filter1d
    t = np.arange(n_frames) / fps
    target = np.zeros((n_frames, 3))
    for code, a, b in visemes:
        target[(t >= a) & (t < b), 1:] = VISEMES[code][1:]
    for (a, b), opening in syllables:
        inside = (t >= a) & (t < b)
        target[inside, 0] = JAW_REST + (opening - JAW_REST) * np.sin(np.pi * (t[inside] - a) / (b - a)) ** 2
    return gaussian_filter1d(target, COARTICULATION * fps, axis=0, mode="nearest")


def blink_signal(n_frames: int, fps: float, rng: np.random.Generator) -> tuple:
    """Blinks: (signal (n_frames,) in 0..1, blink start times in s)."""
    t = np.arange(n_frames) / fps
    out = np.zeros(n_frames)
    starts = []
    s = rng.uniform(0.3, 2.0)
    while s < t[-1] + 1.0 / fps:
        starts.append(float(s))
        u = t - s
        closing = (u >= 0) & (u < BLINK_CLOSING)
        opening = (u >= BLINK_CLOSING) & (u < BLINK_CLOSING + BLINK_OPENING)
        out[closing] = np.sin(0.5 * np.pi * u[closing] / BLINK_CLOSING) ** 2
        out[opening] = np.cos(0.5 * np.pi * (u[opening] - BLINK_CLOSING) / BLINK_OPENING) ** 2
        s += rng.uniform(*BLINK_INTERVAL)
    return out, tuple(starts)


def emphasis_signal(stresses, n_frames: int, fps: float, rng: np.random.Generator) -> np.ndarray:
    """Brow raises (n_frames,): a raised-cosine bump starting at each emphasised vowel."""
    t = np.arange(n_frames) / fps
    out = np.zeros(n_frames)
    for onset, stress in stresses:
        if stress < 2:
            continue
        u = (t - onset + 0.05) / EMPHASIS_LENGTH
        inside = (u >= 0) & (u <= 1)
        out[inside] = np.maximum(out[inside], rng.uniform(0.75, 1.0) * 0.5 * (1 - np.cos(2 * np.pi * u[inside])))
    return out


def _slow(n_frames: int, fps: float, rng: np.random.Generator, n: int, f_lo: float, f_hi: float) -> np.ndarray:
    """A sum of ``n`` sinusoids of random frequency and phase, scaled to peak at 1 or less."""
    t = np.arange(n_frames) / fps
    f = rng.uniform(f_lo, f_hi, n)
    phase = rng.uniform(0, 2 * np.pi, n)
    return np.sin(2 * np.pi * f[:, None] * t + phase[:, None]).sum(axis=0) / n


def emotion_signal(emotion: str, n_frames: int, fps: float, rng: np.random.Generator) -> np.ndarray:
    """The emotion's intensity (n_frames,): about 1 and slowly drifting; 0 for neutral."""
    if not EMOTION_SHAPES[emotion]:
        return np.zeros(n_frames)
    return 1.0 + EMOTION_DRIFT * _slow(n_frames, fps, rng, 3, 0.08, 0.4)


def head_motion(n_frames: int, fps: float, rng: np.random.Generator) -> tuple:
    """Rigid head motion: (parameters (n_frames, 6): rotation vector (rad) and translation (cm),
    transforms (n_frames, 4, 4) acting on column vectors, rotation about :data:`HEAD_PIVOT`)."""
    from scipy.spatial.transform import Rotation
    params = np.empty((n_frames, 6))
    for k in range(3):
        params[:, k] = 3 * HEAD_ROTATION * _slow(n_frames, fps, rng, 3, 0.1, 0.6)
    for k in range(3):
        params[:, 3 + k] = 3 * HEAD_TRANSLATION * _slow(n_frames, fps, rng, 3, 0.1, 0.5)
    R = Rotation.from_rotvec(params[:, :3]).as_matrix()
    T = np.tile(np.eye(4), (n_frames, 1, 1))
    T[:, :3, :3] = R
    T[:, :3, 3] = HEAD_PIVOT - R @ HEAD_PIVOT + params[:, 3:]
    return params, T


def expression_weights(face, speech, emotion: str, intensity, emphasis, blink) -> np.ndarray:
    """The expression weights (n_frames, n_expressions) from the sources, each clipped to 0..1."""
    jaw, rnd, close = speech[:, 0], speech[:, 1], speech[:, 2]
    n = len(jaw)
    w = np.zeros((n, len(face.expression_names)))

    def add(name, value):
        w[:, face.expression_index(name)] += value

    rounding, spread = np.maximum(rnd, 0.0), np.maximum(-rnd, 0.0)
    add("jawOpen", jaw)
    for side in "LR":
        add(f"mouthLowerDown_{side}", 0.3 * jaw)
        add(f"mouthStretch_{side}", 0.45 * spread)
        add(f"mouthPress_{side}", 0.5 * close)
        add(f"eyeBlink_{side}", blink)
    add("mouthFunnel", 0.5 * rounding)
    add("mouthPucker", 0.7 * rounding)
    add("mouthClose", JAW_REST * close)  # the lips meet at the jaw opening between syllables
    add("mouthRollLower", 0.35 * close)
    add("mouthRollUpper", 0.25 * close)
    for name, value in EMOTION_SHAPES[emotion].items():
        add(name, value * intensity)
    for name, value in EMPHASIS_SHAPES.items():
        add(name, value * emphasis)
    return np.clip(w, 0.0, 1.0)


@dataclass(frozen=True, eq=False)
class FaceTake:
    """One synthetic take and its truth.

    Attributes
    ----------
    markers : PointMotion
        The markers as recorded: 109 points, 120 fps, cm, with noise.
    emotion : str
    seed : int
    weights : ndarray of shape (n_frames, n_expressions)
        The true expression weights, over ``face.expression_names``.
    sources : dict of str to ndarray of shape (n_frames, k)
        The source signals by kind: ``speech`` (jaw, round, close),
        ``emotion`` (intensity), ``emphasis`` (brow raise), ``blink``,
        ``head`` (rotation vector in rad, translation in cm);
        :data:`SOURCE_NAMES` names the columns.
    head : ndarray of shape (n_frames, 4, 4)
        The head's rigid transforms (column vectors): a point ``p`` of the
        expressive face goes to ``head[f, :3, :3] @ p + head[f, :3, 3]``.
    visemes : tuple of (code, start_s, end_s)
    blinks : tuple of float
        Start of each blink, s.
    syllables : tuple of (start_s, end_s)
    face : FaceMesh
    layout : MarkerLayout
    """

    markers: PointMotion
    emotion: str
    seed: int
    weights: np.ndarray
    sources: dict
    head: np.ndarray
    visemes: tuple
    blinks: tuple
    syllables: tuple
    face: object
    layout: object

    @property
    def n_frames(self) -> int:
        return self.markers.n_frames

    @property
    def fps(self) -> float:
        return self.markers.fps

    @property
    def viseme_sequence(self) -> tuple:
        """The viseme codes spoken, in order."""
        return tuple(c for c, _, _ in self.visemes)

    def mesh(self, frames=None, *, rigid: bool = True) -> np.ndarray:
        """The true mesh, computed on demand (no noise).

        Parameters
        ----------
        frames : int, slice or index array, optional
            Default every frame: ``n_frames x 11,248 x 3`` float64, about
            160 MB for a 5-second take; ask for the frames you need.
        rigid : bool
            Apply the head motion (the markers have it); False gives the
            expression alone, in the mesh's rest frame.

        Returns
        -------
        ndarray of shape (3-D for several frames, 2-D for an int)
        """
        index = np.arange(self.n_frames)[slice(None) if frames is None else frames]
        v = self.face.deform(self.weights[index])
        if rigid:
            T = self.head[index]
            v = np.einsum("...ij,...vj->...vi", T[..., :3, :3], v) + T[..., None, :3, 3]
        return v

    def true_markers(self, *, rigid: bool = True) -> np.ndarray:
        """The markers without noise (n_frames, n_markers, 3)."""
        return _sample(self.face, self.layout, self.weights, self.head if rigid else None)


def _sample(face, layout, weights, head) -> np.ndarray:
    """The markers on the deformed face (the stable ones at rest: on the skull), moved by ``head``."""
    p = face.deform(weights, vertices=layout.vertices)
    stable = list(layout.regions.get("stable", ()))
    p[:, stable] = face.vertices[np.asarray(layout.vertices)[stable]]
    if head is not None:
        p = np.einsum("fij,fmj->fmi", head[:, :3, :3], p) + head[:, None, :3, 3]
    return p


def face_take(emotion: str = "neutral", *, seed: int = 0, duration: float = DURATION, noise: float = NOISE,
              fps: float = FPS, head_motion_on: bool = True, face=None, layout=None) -> FaceTake:
    """A synthetic take of :data:`SENTENCE` spoken in ``emotion``.

    Parameters
    ----------
    emotion : {"neutral", "sad", "angry", "happy", "surprised"}
    seed : int
        Takes of the same seed speak the same sentence; every stream is
        seeded by ``(seed, emotion)``, so a take is the same for a seed.
    duration : float
        Seconds; a take longer than the sentence repeats it after a pause.
    noise : float
        Standard deviation of the marker noise per coordinate, cm (0.03 cm
        = 0.3 mm); 0 for none.
    fps : float
    head_motion_on : bool
        False keeps the head still.
    face, layout : optional
        Default the built-in ICT face and 109-marker layout.
    """
    from rtedit.face.ict import load_default_face
    from rtedit.face.layout import default_layout
    if emotion not in EMOTIONS:
        raise MotionError(f"unknown emotion {emotion!r}; the built-in takes are {', '.join(EMOTIONS)}")
    if not (np.isfinite(duration) and 0.5 <= duration <= 600):
        raise MotionError(f"duration must be 0.5 to 600 s, got {duration}")
    if not (np.isfinite(noise) and noise >= 0):
        raise MotionError(f"noise must be >= 0, got {noise}")
    face = load_default_face() if face is None else face
    layout = default_layout() if layout is None else layout
    n = int(round(duration * fps)) + 1
    timing = _rng(seed, emotion, "timing")
    visemes, stresses, syllables = speak(n, fps, TEMPO[emotion], timing, start=timing.uniform(0.3, 0.5))
    speech = speech_signals(visemes, syllables, n, fps)
    intensity = emotion_signal(emotion, n, fps, _rng(seed, emotion, "emotion"))
    emphasis = emphasis_signal(stresses, n, fps, _rng(seed, emotion, "emphasis"))
    blink, blinks = blink_signal(n, fps, _rng(seed, emotion, "blink"))
    params, head = head_motion(n, fps, _rng(seed, emotion, "head"))
    if not head_motion_on:
        params, head = np.zeros_like(params), np.tile(np.eye(4), (n, 1, 1))
    weights = expression_weights(face, speech, emotion, intensity, emphasis, blink)
    positions = _sample(face, layout, weights, head)
    if noise:
        positions = positions + _rng(seed, emotion, "noise").normal(0.0, noise, positions.shape)
    markers = PointMotion(positions, fps, layout.names, layout.regions, face.units, "markers")
    sources = {"speech": speech, "emotion": intensity[:, None], "emphasis": emphasis[:, None],
               "blink": blink[:, None], "head": params}
    for a in (weights, head, *sources.values()):
        a.setflags(write=False)
    end = n / fps
    return FaceTake(markers, emotion, int(seed), weights, sources, head,
                    tuple(v for v in visemes if v[1] < end), blinks, tuple(s for s, _ in syllables if s[0] < end),
                    face, layout)


def face_takes(emotions=EMOTIONS, *, seed: int = 0, duration: float = DURATION, noise: float = NOISE) -> dict:
    """One take per emotion, the same sentence: ``{emotion: FaceTake}``."""
    return {e: face_take(e, seed=seed, duration=duration, noise=noise) for e in emotions}
