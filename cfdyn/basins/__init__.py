"""Every attractor at one speed: starts (Sobol or a grid), the finder with its early stop at
known attractors, and the result with its basin fractions (docs/attractors.md).  The public
function is ``cfdyn.attractors`` (``api.attractors``); this package is named for what it
holds, so that it does not shadow that name on ``cfdyn``."""
