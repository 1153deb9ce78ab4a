#pragma once
// Modes and constraints declared in the scene file's `constraint_graph`
// section (docs/constraint-graph.md): additional constraints (pointing,
// distance, loop closure, joint ranges), constraints shared by every mode,
// additional modes and constraints and neighbours of existing ones. The
// scene module keeps the section as plain data (Scene::constraint_graph);
// this is where it is read.
#include "foliate/graph/constraint_graph.hpp"

namespace foliate {

/// The section's `generate` key (default true): whether
/// build_pick_place_graph generates the pick / place / hand-over modes
/// before adding the declared ones. InputError(scene file,
/// "constraint_graph.generate", reason) for a value that is not true or
/// false, or a section that is not a map.
bool scene_declares_generated_graph(const Scene& scene);

/// Adds what `graph.scene()`'s `constraint_graph` section declares (nothing
/// when the scene has no section): its constraints (constrained the robot:
/// subject -1), its shared constraints, its new modes (with the entering
/// constraints of their attachments, attachment_constraints.hpp) and what
/// it adds to existing modes (constraints, neighbours in both directions).
/// Every declared constraint must depend on a controllable coordinate in
/// each mode that holds it (shared ones: in every mode; unused ones: in
/// some mode). Throws InputError(scene file, line, "constraint_graph.…",
/// reason) for every bad field: unknown keys and names, wrong types,
/// duplicate names or modes, dangling neighbours, constraints without
/// dependence on any controllable coordinate.
void add_scene_declarations(ConstraintGraph& graph);

}  // namespace foliate
