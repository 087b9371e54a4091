"""Studies of the noise itself, not of its speed: the figures of Perlin's two 2002 changes
(:mod:`.figures`), the measurements behind them (:mod:`.artefacts`) and preview images of
volumes (:mod:`.preview`). Each module needs matplotlib only where it draws.
"""
