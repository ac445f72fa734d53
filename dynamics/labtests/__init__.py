"""Laboratory tests on bonded concrete specimens (SPEC 4.3–4.5): drivers over ``dynamics`` kernels.

- ``uniaxial``: compression between platens, the SPEC 4.3 measurements, ``summary.json``;
- ``cube``: the same on a cube (prism) specimen;
- ``brazilian``: tensile splitting of a disc, 2P/(π D t);
- ``impact``: a steel sphere dropped on a disc, broken bonds and fragments against speed.
"""
