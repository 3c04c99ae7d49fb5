"""Test helper: interrupt a run after its first chunk (a simulated Ctrl-C) and resume it."""

import pytest
from heteroagg import Simulation


def interrupt_after_first_chunk(config, checkpoint, chunk_events):
    """Run ``config`` in chunks of ``chunk_events``, raise KeyboardInterrupt after the first chunk
    (the run writes its checkpoint), and return the encounter counts the callback saw."""
    calls = []

    def interrupt(progress):
        calls.append(progress["encounters"])
        if len(calls) == 1:
            raise KeyboardInterrupt

    sim = Simulation(config)
    sim.chunk_events = chunk_events
    with pytest.raises(KeyboardInterrupt):
        sim.run(checkpoint=checkpoint, callback=interrupt)
    return calls
