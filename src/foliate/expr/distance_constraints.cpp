#include "foliate/expr/distance_constraints.hpp"

#include <cmath>
#include <map>
#include <set>

#include "foliate/core/error.hpp"

namespace foliate {
namespace {

const std::vector<CollisionShape>& body_shapes(const Scene& scene, const BodyRef& b) {
  switch (b.kind) {
    case BodyKind::kLink:
      return scene.model.link(b.index).collision;
    case BodyKind::kObstacle:
      return scene.obstacles[static_cast<std::size_t>(b.index)].shapes;
    case BodyKind::kObject:
      break;
  }
  return scene.objects[static_cast<std::size_t>(b.index)].shapes;
}

// Collects the shapes of bodies once and the pairs between them.
class PairBuilder {
 public:
  explicit PairBuilder(ExpressionGraph& graph) : graph_(graph) {}

  void add_body_pair(const BodyRef& a, const BodyRef& b) {
    const std::vector<int>& sa = shapes_of(a);
    const std::vector<int>& sb = shapes_of(b);
    for (int i : sa) {
      for (int k : sb) rows_.pairs.emplace_back(i, k);
    }
  }
  DistanceRowSet finish(double margin, double activation) {
    rows_.margin = margin;
    rows_.activation = activation;
    return std::move(rows_);
  }

 private:
  const std::vector<int>& shapes_of(const BodyRef& body) {
    const auto key = std::make_pair(static_cast<int>(body.kind), body.index);
    auto it = indices_.find(key);
    if (it != indices_.end()) return it->second;
    std::vector<int> ids;
    const std::vector<CollisionShape>& shapes = body_shapes(graph_.scene(), body);
    const int frame = graph_.body_frame(body).node;
    for (std::size_t s = 0; s < shapes.size(); ++s) {
      ids.push_back(static_cast<int>(rows_.shapes.size()));
      rows_.shapes.push_back({body, static_cast<int>(s), frame, shapes[s], shapes[s].bounding_radius()});
    }
    return indices_.emplace(key, std::move(ids)).first->second;
  }

  ExpressionGraph& graph_;
  DistanceRowSet rows_;
  std::map<std::pair<int, int>, std::vector<int>> indices_;
};

void check_distances(const ExpressionGraph& graph, double margin, double activation,
                     const std::string& name) {
  if (!std::isfinite(margin) || !std::isfinite(activation) || activation < margin) {
    graph.input_error("constraints." + name, "needs finite margin <= activation (margin " +
                                                 std::to_string(margin) + " m, activation " +
                                                 std::to_string(activation) + " m)");
  }
}

}  // namespace

Constraint collision_avoidance(ExpressionGraph& graph, const CollisionChecker& checker,
                               const CollisionAvoidanceSettings& settings, std::string name) {
  const Scene& scene = graph.scene();
  if (&checker.scene() != &scene)
    throw UsageError("collision_avoidance: the checker was built for another scene");
  check_distances(graph, settings.margin, settings.activation, name);
  using Key = std::pair<std::pair<int, int>, std::pair<int, int>>;
  auto key = [](const BodyRef& a, const BodyRef& b) {
    std::pair<int, int> x{static_cast<int>(a.kind), a.index}, y{static_cast<int>(b.kind), b.index};
    return x < y ? Key{x, y} : Key{y, x};
  };
  std::set<Key> skip;
  for (std::size_t i = 0; i < settings.excluded.size(); ++i) {
    const std::string field = "constraints." + name + ".excluded[" + std::to_string(i) + "]";
    skip.insert(key(graph.find_body(settings.excluded[i].first, field),
                    graph.find_body(settings.excluded[i].second, field)));
  }
  for (const auto& [a, b] : scene.allowed_pairs) {
    const std::string field = "allowed_collisions";  // names the loader checked
    skip.insert(key(graph.find_body(a, field), graph.find_body(b, field)));
  }
  for (const auto& [a, b] : checker.excluded_link_pairs()) {
    skip.insert(key(graph.find_body(a), graph.find_body(b)));
  }

  PairBuilder builder(graph);
  auto consider = [&](const BodyRef& a, const BodyRef& b) {
    if (skip.count(key(a, b)) == 0) builder.add_body_pair(a, b);
  };
  const auto& links = scene.model.links();
  std::vector<BodyRef> link_bodies;
  for (std::size_t l = 0; l < links.size(); ++l) {
    if (!links[l].collision.empty()) link_bodies.push_back({BodyKind::kLink, static_cast<int>(l)});
  }
  if (settings.self) {
    for (std::size_t i = 0; i < link_bodies.size(); ++i) {
      for (std::size_t k = i + 1; k < link_bodies.size(); ++k) consider(link_bodies[i], link_bodies[k]);
    }
  }
  if (settings.obstacles) {
    for (const BodyRef& l : link_bodies) {
      for (std::size_t o = 0; o < scene.obstacles.size(); ++o)
        consider(l, {BodyKind::kObstacle, static_cast<int>(o)});
    }
  }
  if (settings.objects) {
    for (std::size_t o = 0; o < scene.objects.size(); ++o) {
      if (scene.objects[o].shapes.empty()) continue;
      const BodyRef object{BodyKind::kObject, static_cast<int>(o)};
      for (const BodyRef& l : link_bodies) consider(object, l);
      for (std::size_t k = 0; k < scene.obstacles.size(); ++k)
        consider(object, {BodyKind::kObstacle, static_cast<int>(k)});
      for (std::size_t k = o + 1; k < scene.objects.size(); ++k) {
        if (!scene.objects[k].shapes.empty()) consider(object, {BodyKind::kObject, static_cast<int>(k)});
      }
    }
  }
  Constraint c(std::move(name), graph);
  c.set_distance_rows(builder.finish(settings.margin, settings.activation));
  return c;
}

Constraint distance_constraint(ExpressionGraph& graph, std::string_view a, std::string_view b, double margin,
                               double activation, std::string name) {
  const std::string field = "constraints." + name;
  check_distances(graph, margin, activation, name);
  const BodyRef ba = graph.find_body(a, field + ".a");
  const BodyRef bb = graph.find_body(b, field + ".b");
  if (ba == bb)
    graph.input_error(field, "a body's distance to itself is no constraint ('" + std::string(a) + "')");
  for (const auto& [body, n] : {std::pair{ba, a}, std::pair{bb, b}}) {
    if (body_shapes(graph.scene(), body).empty()) {
      graph.input_error(field, "body '" + std::string(n) + "' has no collision shapes");
    }
  }
  PairBuilder builder(graph);
  builder.add_body_pair(ba, bb);
  Constraint c(std::move(name), graph);
  c.set_distance_rows(builder.finish(margin, activation));
  return c;
}

}  // namespace foliate
