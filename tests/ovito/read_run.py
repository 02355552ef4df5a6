"""OVITO reads a springnet run folder written with --dump N --dump-bonds: network.data as the
topology, dump.lammpstrj as the trajectory (with image flags), dump.bonds.lammpstrj as the bonds
of each frame. Prints one JSON line: the frame count, the particles and bonds OVITO holds at the
last frame, the bond properties it loaded, and how many nodes carry a non-zero image flag."""

import json
import sys

from ovito.io import import_file
from ovito.modifiers import LoadTrajectoryModifier

run = sys.argv[1]
pipeline = import_file(f"{run}/network.data", atom_style="bond")
positions = LoadTrajectoryModifier()
positions.source.load(f"{run}/dump.lammpstrj")
pipeline.modifiers.append(positions)
bonds = LoadTrajectoryModifier()
bonds.source.load(
    f"{run}/dump.bonds.lammpstrj",
    columns=["Particle Identifiers.1", "Particle Identifiers.2", "Length", "Extension"],
)
pipeline.modifiers.append(bonds)
frames = pipeline.source.num_frames
frames = max(frames, positions.source.num_frames)
last = pipeline.compute(frames - 1)
props = sorted(last.particles.bonds.keys())
extension = last.particles.bonds["Extension"]
step_of = last.attributes.get("Timestep", None)
# The image flags, as OVITO reads them from the trajectory alone (loading the bonds gives them
# to the bonds instead).
alone = import_file(f"{run}/dump.lammpstrj").compute(frames - 1)
if "Periodic Image" in alone.particles.keys():
    crossed = int(sum(1 for v in alone.particles["Periodic Image"] if any(v)))
else:
    crossed = None
print(
    json.dumps(
        {
            "frames": frames,
            "particles": last.particles.count,
            "bonds": last.particles.bonds.count,
            "bond_properties": props,
            "max_extension": float(max(extension)) if len(extension) else None,
            "timestep": int(step_of) if step_of is not None else None,
            "nodes_with_image_flags": crossed,
        }
    )
)
