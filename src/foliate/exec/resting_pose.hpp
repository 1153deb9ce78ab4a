#pragma once
// Where a released object comes to rest (the drop disturbance of
// docs/execution.md): straight down onto the highest surface below it.
#include <optional>

#include "foliate/core/types.hpp"
#include "foliate/scene/scene.hpp"

namespace foliate {

/// The placed attachment of object `object`, released at T_world_object at
/// time t: on the highest upward-facing surface whose plane lies below the
/// object's origin and whose footprint (its obstacle's shapes, or its
/// placement regions when it names no obstacle) holds the origin's
/// projection; resting on the stable face whose normal points most
/// downward, turned by the smallest rotation that puts that face down (so
/// position and heading change as little as possible). nullopt when no
/// surface lies below or the object has no stable face. Throws UsageError
/// for an object index out of range.
std::optional<Attachment> resting_attachment(const Scene& scene, int object, const Iso3& T_world_object,
                                             double t);

}  // namespace foliate
