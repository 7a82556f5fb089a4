#pragma once
// Seeded random scenes for soak tests and scaling benchmarks. The generator writes scene-file YAML
// (the same format as scenes/*.yaml) so a generated scene goes through the one scene loader and
// can be kept, diffed and re-run like a built-in one.

#include <cstdint>
#include <string>

namespace nbv::scene {

/// A table in front of the arm (the bin_picking layout: table top at z = 0.6 m, x 0.6-1.3 m,
/// y -0.5-0.5 m, back wall, same start configuration) with random objects standing on it.
/// Valid by construction: every object stands on the table top inside the exploration volume, no
/// two footprints overlap (2 cm apart at least), nothing rises above 0.25 m over the table or
/// comes nearer the robot than x = 0.65 m, so the start configuration is free.
///
/// The room layout (scaling benchmarks, issue 14) is a room-size cell: an exploration volume of
/// 4 x 3 x 1.7 m (x 0.5-4.5, y -1.5-1.5, z 0-1.7) in front of the same arm (starting as in
/// shelf_cabinet, outside the volume), closed by walls, with five tables (the table layout's one
/// first) the objects are spread over; most of it is out of the arm's reach, as in a real cell the
/// arm only partly covers.
///
/// The open layout (issue 21) is a real cell: the table layout's exploration volume, start
/// configuration and object footprint area, the objects on the table or on the floor (seeded),
/// and the background where a real cell has it, beyond the point-cloud filter volume (twice the
/// exploration volume's side: x -0.05-1.95, y -1.2-1.2 m): three walls (behind the objects and
/// at both sides) each 3-6 m from the exploration volume's centre, or no walls at all, on a floor
/// that reaches the walls (12 x 12 m without walls). OpenWalls picks the variant; `Near` is the
/// same scene (same objects, same support) with its background moved inside the filter volume,
/// the reference of issue 21's views target.
enum class ClutterLayout { Table, Room, Open };

/// The open layout's background.
enum class OpenWalls {
  Auto,  ///< drawn from the seed: no walls (one seed in three) or far walls
  Far,   ///< three walls, each 3-6 m from the volume's centre (distances drawn from the seed)
  None,  ///< floor only
  Near,  ///< the table layout's background, inside the filter volume: its 3.4 x 2.3 m floor and a
         ///< back wall at x = 1.88 m, 1.45 m tall (no side walls: they would be within reach)
};

struct ClutterOptions {
  int objects = 8;              ///< primitives and meshes on the table(s), 1-30 (room: 1-80)
  bool meshes = true;           ///< also lay out the bottle mesh (scenes/meshes/bottle.obj)
  ClutterLayout layout = ClutterLayout::Table;
  OpenWalls walls = OpenWalls::Auto;  ///< open layout only
};

/// Scene-file YAML of the clutter scene for `seed`; the same seed gives the same text.
/// InputError when options.objects is outside 1-30 (room: 1-80).
std::string generateClutterScene(std::uint64_t seed, const ClutterOptions& options = {});

}  // namespace nbv::scene
