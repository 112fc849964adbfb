#include "neighbours/aabb_tree.hpp"

#include <cstdint>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_object.h>

namespace sprat {

struct AabbTree::Tree {
  std::vector<std::uint32_t> index;  // each object's user data points at its particle's index
  std::vector<std::shared_ptr<fcl::Sphered>> spheres;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  fcl::DynamicAABBTreeCollisionManagerd manager;
};

AabbTree::AabbTree() = default;
AabbTree::~AabbTree() = default;
AabbTree::AabbTree(const AabbTree&) {}
AabbTree& AabbTree::operator=(const AabbTree& other) {
  if (this != &other) tree_.reset();
  return *this;
}
AabbTree::AabbTree(AabbTree&&) noexcept = default;
AabbTree& AabbTree::operator=(AabbTree&&) noexcept = default;

namespace {
struct Search {
  const Particles* p;
  double skin;
  std::vector<ParticlePair>* pairs;
};

std::uint32_t index_of(const fcl::CollisionObjectd* o) { return *static_cast<const std::uint32_t*>(o->getUserData()); }

// FCL calls this for each pair of overlapping boxes; false: go on.
bool keep_if_near(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* data) {
  const Search& s = *static_cast<const Search*>(data);
  const std::uint32_t i = index_of(a), j = index_of(b);
  if (within_skin(*s.p, i, j, s.skin))
    s.pairs->push_back(i < j ? ParticlePair{i, j} : ParticlePair{j, i});
  return false;
}
}  // namespace

void AabbTree::find_pairs(const Particles& p, double skin, std::vector<ParticlePair>& pairs) {
  const std::size_t n = p.size();
  const bool fresh = !tree_ || tree_->objects.size() != n;
  if (fresh) tree_ = std::make_unique<Tree>();
  Tree& t = *tree_;
  if (fresh) t.index.reserve(n);  // never reallocated: the objects point into it
  for (std::size_t i = 0; i < n; ++i) {
    // The hair: 1e-9 of the radius is far above the boxes' rounding and far
    // below anything that would add many pairs.
    const double r = (p.bounding_radius(i) + 0.5 * skin) * (1 + 1e-9);
    if (fresh) {
      t.spheres.push_back(std::make_shared<fcl::Sphered>(r));
      t.objects.push_back(std::make_unique<fcl::CollisionObjectd>(t.spheres.back()));
      t.index.push_back(static_cast<std::uint32_t>(i));
      t.objects.back()->setUserData(&t.index.back());
    } else if (t.spheres[i]->radius != r) {
      t.spheres[i]->radius = r;
      t.spheres[i]->computeLocalAABB();
    }
    t.objects[i]->setTranslation(fcl::Vector3d(p.position[i].x(), p.position[i].y(), 0));
    t.objects[i]->computeAABB();
  }
  if (fresh) {
    std::vector<fcl::CollisionObjectd*> all;
    all.reserve(n);
    for (const auto& o : t.objects) all.push_back(o.get());
    t.manager.registerObjects(all);
    t.manager.setup();
  } else {
    t.manager.update();
  }
  Search s{&p, skin, &pairs};
  t.manager.collide(&s, keep_if_near);
}

}  // namespace sprat
