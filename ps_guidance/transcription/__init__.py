"""Problem + mesh -> CasADi NLP (LGL collocation, segments, D², scaling, linkage)."""
from ps_guidance.transcription.lgl_transcription import (
    PhaseLayout,
    TranscribedProblem,
    TranscriptionOptions,
    transcribe,
)
from ps_guidance.transcription.mesh import Mesh, PhaseMesh

__all__ = ["Mesh", "PhaseLayout", "PhaseMesh", "TranscribedProblem", "TranscriptionOptions", "transcribe"]
