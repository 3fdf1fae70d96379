"""The planning package under `argus_kernel.rerouting` (paper Algorithm 1; SPEC §4), one job a module:
`reference` (the Bézier reference path and its dense waypoints), `grid` (the occupancy map), `raster`
(cell look-ups and segment checks), `search` (A* with penalties), `smoothing` (shortcut, resample, moving
average with the re-check). `argus_kernel.rerouting` is the driver on top: Algorithm 1 at one frame."""
