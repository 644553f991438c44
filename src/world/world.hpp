// World: the bodies, their contacts and the step pipeline.
//
// Owns every body (grains, fixed walls, kinematically driven bodies such as the plate)
// as structure-of-arrays, the candidate pair list with its contact history, and the
// per-step force records. One step (velocity Verlet, see ARCHITECTURE.md) is
//   1. kick + drift:  v += F/m dt/2, x += v dt (driven bodies: x += v_prescribed dt)
//   2. world-frame corners of every moving body, once
//   3. Verlet list rebuilt when any body has moved more than half the skin
//   4. pair loop: overlap geometry + contact law -> one force record per pair
//   5. gather: each body sums its pairs in tag-key order (+ gravity)
//   6. kick:          v += F/m dt/2
// Steps 1, 2, 4, 5, 6 are loops over independent records, run on the World's
// ThreadPool in static chunks (world/thread_pool.hpp); no atomics on sums and no
// reduction whose order depends on the schedule, so the state is bit-identical for any
// thread count. An unprofiled step makes three dispatches: 1+2+list check, 4, 5+6.
//
// Identity is the tag, not the storage index: pairs are keyed and sorted by
// (lower tag, higher tag) and each body gathers in key order, so reordering storage
// changes no bit of the result.
//
// Rejected: atomic force accumulation (schedule-dependent sums); a contact map
// (hash lookups in the hot loop); a separate wall-contact code path (walls and the
// plate are bodies of infinite mass under the same law, as in Matuttis & Chen 2014).
#pragma once

#include "broadphase/candidate_pairs.hpp"
#include "contact/contact_batch.hpp"
#include "contact/contact_law.hpp"
#include "geometry/convex_polygon.hpp"
#include "geometry/overlap.hpp"
#include "world/energy_ledger.hpp"
#include "world/step_profile.hpp"
#include "world/thread_pool.hpp"

#include <polydem/vec2.hpp>

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace polydem {

class ByteReader;
class ByteWriter;

/// Bumped whenever a change to the step changes the bits it computes (another overlap
/// path, another sine): files cached by other code, such as deposited beds, are then
/// not taken for what this code would compute. The golden tests record it with their
/// numbers: bump it, regenerate them and commit both together (tests/golden/README.md).
inline constexpr std::uint32_t kEngineRevision = 2;

enum class Motion : std::uint8_t {
  Dynamic,  ///< moves under forces
  Fixed,    ///< never moves (walls)
  Driven,   ///< moves with a prescribed velocity, has no response of its own (the plate)
};

struct WorldSettings {
  double timeStep = 2.5e-6;  ///< dt (s)
  Vec2 gravity{0.0, -9.81};  ///< m/s^2
  ContactParams contact;     ///< the contact law's parameters
  double verletSkin = 5e-4;  ///< extra reach of the candidate list (m)
  int threads = 1;           ///< threads for the step, the calling thread included
  /// Loops shorter than this run on the calling thread whatever `threads` says (waking
  /// the workers costs more than it saves there: a body costs 10-30 ns in a loop, a
  /// dispatch to spinning workers about a microsecond). Results do not depend on it.
  std::int64_t minParallelIterations = 1024;
};

struct BodyState {
  std::uint32_t tag = 0;
  Motion motion = Motion::Dynamic;
  Vec2 position;               ///< centre of mass (m)
  double angle = 0.0;          ///< cumulative rotation (rad), never wrapped
  Vec2 velocity;               ///< m/s
  double angularVelocity = 0;  ///< rad/s
  Vec2 force;                  ///< N: contacts (+ gravity for dynamic bodies) of the last step
  double torque = 0.0;         ///< N m
  double mass = 0.0;           ///< kg (infinite for walls and driven bodies)
  double momentOfInertia = 0;  ///< kg m^2 about the centre of mass (infinite likewise)
  double area = 0.0;           ///< m^2
  double boundingRadius = 0;   ///< m, about the centre of mass
};

struct ContactRecord {
  std::uint32_t tagA = 0;       ///< lower tag
  std::uint32_t tagB = 0;       ///< higher tag
  double area = 0.0;            ///< overlap area (m^2)
  Vec2 point;                   ///< overlap centroid, where the force acts (m)
  Vec2 normal;                  ///< unit, from A to B
  double normalForce = 0.0;     ///< F_N (N), >= 0
  double tangentialForce = 0;   ///< F_T (N) along t = n turned +90 deg; force on A is -F_N n + F_T t
  double tangentialSpring = 0;  ///< Cundall-Strack spring S (N)
};

/// What findNumericalProblem found, with the tags and values for the message.
struct NumericalProblem {
  enum class Kind : std::uint8_t { None, NotFinite, Overlap };
  Kind kind = Kind::None;
  std::uint32_t tagA = 0;        ///< the body with the non-finite state, or the lower tag of the contact
  std::uint32_t tagB = 0;        ///< the contact's higher tag
  double overlapFraction = 0.0;  ///< overlap / area of the smaller body
  std::string description;       ///< the step, the tags and the values, in words
  explicit operator bool() const { return kind != Kind::None; }
};

class World {
 public:
  explicit World(const WorldSettings& settings);

  /// A dynamic grain of areal density `density` (kg/m^2); `shape` in any frame: it is
  /// moved so that its centroid lands on `position`, then turned by `angle`.
  std::uint32_t addGrain(const ConvexPolygon& shape, Vec2 position, double angle, double density,
                         Vec2 velocity = {}, double angularVelocity = 0.0);
  /// A fixed body, corners in world coordinates.
  std::uint32_t addWall(const ConvexPolygon& worldShape);
  /// A kinematically driven body, corners in world coordinates.
  std::uint32_t addDrivenBody(const ConvexPolygon& worldShape, Vec2 velocity, double angularVelocity = 0.0);
  void setDrivenVelocity(std::uint32_t tag, Vec2 velocity, double angularVelocity = 0.0);
  /// A driven body set free: from now on it moves under gravity and its contacts, with
  /// the mass and moment of inertia of its shape at `density` (kg/m^2), from its present
  /// velocity. A buried plate left to find its own support is one.
  void releaseDrivenBody(std::uint32_t tag, double density);
  /// A dynamic body made driven (infinite mass, moving by setDrivenVelocity from now on,
  /// its present velocity until then). With the energy ledger on, the kinetic energy it
  /// takes out of the world is booked as work of the driven bodies, so the balance holds.
  void driveBody(std::uint32_t tag);
  /// Room for `bodies` bodies with `corners` corners in all, so that adding them
  /// allocates each array once: growth by doubling would leave the freed smaller arrays
  /// in the heap (a third of the peak memory of a 12000-grain bed built grain by grain).
  /// Never changes a result.
  void reserve(std::size_t bodies, std::size_t corners);
  /// Friction coefficient of all contacts from now on (deposition is frictionless), for
  /// every pair of materials.
  void setFriction(double mu);
  /// Contact law parameters from now on, for every pair of materials; the contact
  /// history is kept.
  void setContactParams(const ContactParams& params);

  /// Materials: every body has a material index (0 unless set), and the contact law's
  /// parameters are looked up per pair of materials in a symmetric table of
  /// materialCount x materialCount entries (row-major). A new world has one material
  /// whose parameters are settings().contact.
  void setContactTable(std::uint32_t materialCount, const std::vector<ContactParams>& table);
  std::uint32_t materialCount() const { return materialCount_; }
  const ContactParams& contactParams(std::uint32_t materialA, std::uint32_t materialB) const;
  void setMaterial(std::uint32_t tag, std::uint32_t material);
  std::uint32_t material(std::uint32_t tag) const;

  /// Starts the energy ledger (world/energy_ledger.hpp) from the present state: the
  /// totals start at zero and the initial energy is the kinetic energy plus the energy
  /// of the tangential springs now. Off by default (the pullout runs without it); on,
  /// it costs one more pass over the pairs per step. Never changes the motion.
  void enableEnergyLedger();
  bool energyLedgerEnabled() const { return energyLedgerOn_; }
  /// The ledger as of the last step; all zero when it is off.
  EnergyBalance energyBalance() const;
  void setTimeStep(double dt);
  /// Removes the bodies for which remove(tag) is true; their contacts go with them.
  template <class Predicate>
  void removeBodiesIf(Predicate remove);

  /// Puts the bodies into storage in the order of `tagOrder` (a permutation of
  /// tags()). Identity, contact history and every future result stay the same, bit
  /// for bit; only memory locality changes.
  void reorderStorage(const std::vector<std::uint32_t>& tagOrder);

  void step();
  void advance(long steps);
  /// Called before each step with the World that takes it, to set driven velocities (a
  /// drive's table): under mpirun that is this rank's domain, not *this
  /// (world/domain_decomposition.hpp), so it must reach the world only through its argument.
  using BeforeStep = std::function<void(World&)>;
  /// `steps` steps, `beforeEachStep` (when set) before each. Under mpirun with more than
  /// one rank the steps are shared out by slabs of grains, with the same bits.
  void advance(long steps, const BeforeStep& beforeEachStep);
  /// From now on every step adds the wall time of its stages to `*profile` (not
  /// owned; it must outlive its use); nullptr (the default) stops the timing.
  /// Never changes a result.
  void setStepProfile(StepProfile* profile) { profile_ = profile; }

  const WorldSettings& settings() const { return settings_; }
  /// Threads and the parallel threshold from now on; never changes a result.
  void setThreads(int threads, std::int64_t minParallelIterations);
  /// Rebuilds the candidate list now, as a step does when some body has moved more than
  /// half the skin (the benchmark of the rebuild times this). The touching pairs keep
  /// their history.
  void rebuildCandidateList() { rebuildCandidates(); }
  double time() const { return time_; }
  long stepCount() const { return stepCount_; }
  std::size_t bodyCount() const { return tag_.size(); }
  std::size_t cornerCount() const { return localVertexX_.size(); }
  std::vector<std::uint32_t> tags() const;  ///< in storage order
  /// Tags of the grains (the dynamic bodies), in storage order.
  std::vector<std::uint32_t> grainTags() const;
  std::size_t grainCount() const;
  /// The highest grain centre (m); 0 without grains (a bed's floor).
  double highestGrainCentre() const;
  /// Total mass of the grains (kg).
  double grainMass() const;
  BodyState body(std::uint32_t tag) const;
  /// Corners of the body in world coordinates, as of the last step.
  ConvexPolygon worldShape(std::uint32_t tag) const;
  /// Corners in the body frame (centroid at the origin, angle 0).
  ConvexPolygon localShape(std::uint32_t tag) const;
  /// Contacts with positive overlap, in key order.
  std::vector<ContactRecord> contacts() const;
  std::size_t candidatePairCount() const { return pairA_.size(); }
  std::size_t contactCount() const;
  long candidateListBuilds() const { return listBuilds_; }

  /// Translational + rotational kinetic energy of the dynamic bodies (J per unit depth).
  double kineticEnergy() const;
  Vec2 linearMomentum() const;
  /// About the origin, of the dynamic bodies (kg m^2/s).
  double angularMomentum() const;
  /// The first sign of a numerical blow-up: a non-finite position, velocity or force,
  /// or a contact whose overlap exceeds `maxOverlapFraction` of the smaller body's area.
  NumericalProblem findNumericalProblem(double maxOverlapFraction) const;

  /// 64-bit FNV-1a over the full dynamic state and contact history, in tag order.
  std::uint64_t stateHash() const;

  /// The complete state, everything a bit-identical continuation needs, as bytes
  /// (format in world_serialization.cpp). Thread count is not part of the state.
  std::vector<char> serialize() const;
  /// Inverse of serialize(); throws FormatError for anything that is not such a state.
  static World deserialize(const char* data, std::size_t size, int threads);

 private:
  /// indexOfTag_ of a tag whose body was removed (or a pair without a source).
  static constexpr std::uint32_t kNoIndex = std::numeric_limits<std::uint32_t>::max();
  std::uint32_t addBody(const ConvexPolygon& bodyShape, Vec2 position, double angle, Motion motion,
                        double density, Vec2 velocity, double angularVelocity);
  std::size_t indexOf(std::uint32_t tag) const;
  double bodyKineticEnergy(std::size_t index) const;  ///< a dynamic body's, translation and rotation
  void removeMarked(const std::vector<char>& removeByIndex);
  void rebuildIncidence();
  /// Calls f on every array with one entry per body (not the ragged corner arrays or
  /// vertexBegin_, which is derived): the one list that removal and reordering share.
  template <class F>
  void forEachBodyArray(F&& f) {
    forEachBodyArrayMember([this, &f](auto member) { f(this->*member); });
  }
  /// The same list as pointers to members, to walk two worlds' arrays together.
  template <class F>
  static void forEachBodyArrayMember(F&& f) {
    f(&World::x_), f(&World::y_), f(&World::angle_), f(&World::vx_), f(&World::vy_), f(&World::omega_);
    f(&World::fx_), f(&World::fy_), f(&World::torque_), f(&World::inverseMass_), f(&World::inverseInertia_);
    f(&World::tag_), f(&World::motion_), f(&World::mass_), f(&World::inertia_), f(&World::area_);
    f(&World::radius_), f(&World::buildX_), f(&World::buildY_), f(&World::vertexCount_), f(&World::material_);
  }
  /// Appends body `index` of `from`, a world with the same bodies and contact table (a
  /// rank's domain takes a grain from the whole state): same tag, shape and state, no
  /// pairs. The world corners are left to updateWorldVertices.
  void appendBodyOf(const World& from, std::size_t index);
  friend class DomainStepper;  // world_domain.cpp: a rank's share of the steps
  /// False (nothing done) unless more than one rank shares the steps; then all of them.
  bool advanceDecomposed(long steps, const BeforeStep& beforeEachStep);
  void kickDriftOf(std::int64_t i, double dt, double halfDt);
  void kickOf(std::int64_t i, double halfDt);
  void updateWorldVertices();
  /// Bodies [begin, end)'s corners in world coordinates (their sines four at a time).
  void updateWorldVerticesIn(std::int64_t begin, std::int64_t end);
  void updateWorldVerticesOf(std::int64_t i);
  void placeCornersOf(std::int64_t i, double sine, double cosine);
  bool movedPastHalfSkin(std::int64_t i) const;
  bool candidateListStale() const;
  void rebuildCandidates();
  /// newKeys_ from the first `blocks` of blockKeys_ (each sorted): one sorted list.
  void mergeBlockKeys(int blocks);
  void computePairForces();
  /// A touching pair waiting in a ContactBatch for its law: where its forces go.
  struct TouchingPair {
    std::uint32_t pair;
    Vec2 armA, armB;  ///< m: from A's and B's centres to the contact point
    Vec2 point, normal;
    double area;
  };
  /// Pair p's overlap; if it touches, its law's inputs appended to `batch` and `touching`
  /// filled (true), else its forces and spring zeroed (false).
  bool addTouchingPair(std::int64_t p, ContactBatch& batch, TouchingPair& touching);
  /// The law on every contact of `batch`, its forces, spring and contact written to
  /// the pairs; the batch emptied.
  void writeContactBatch(ContactBatch& batch, const TouchingPair* touching, double dt, TangentialLawKind law);
  void gatherForces();
  void gatherForcesOf(std::int64_t i);
  /// The candidate list rebuilt if `stale`, then the pair forces (both steps' paths).
  void pairForcesAfterListCheck(bool stale, StageClock& clock);
  void computeForces(StageClock& clock);
  /// deserialize, with the checks of validateLoadedState only when `validate`.
  static World deserializeState(const char* data, std::size_t size, int threads, bool validate);
  /// Everything after the header of a serialized state; no checks beyond sizes.
  static World readBody(ByteReader& reader, int threads);
  void writeBody(ByteWriter& writer) const;
  /// The state between the ranks of one run (world_domain.cpp): serialize()'s bytes
  /// without the envelope, whose checksum guards files, not memory (two passes over
  /// the state per call), and read without validateLoadedState's checks: the ranks
  /// step the state rank 0 is stepping, a blown-up one too (the runner reports it
  /// after the chunk, as in one process).
  std::vector<char> serializeForRanks() const;
  static World deserializeForRanks(const char* data, std::size_t size, int threads);
  void validateLoadedState() const;
  // Energy ledger (world_energy.cpp): the force parts of every pair at the last force
  // evaluation, and the step's work by part, from the trapezoid over the step.
  PairEnergy energyPartsOf(std::size_t pair) const;
  void recordEnergyParts();
  /// The step's work: computeStepWork (per pair, into pairStepWork_), then booked in key
  /// order (bookPairWork) and gravity's in tag order (gravityWorkOf), so that the ranks
  /// of a decomposed step can book the same sums on rank 0.
  void accountStepEnergy();
  void computeStepWork();
  static void bookPairWork(EnergyTotals& totals, const PairStepWork& work);
  double gravityWorkOf(std::size_t i) const;

  WorldSettings settings_;
  double time_ = 0.0;
  long stepCount_ = 0;
  bool forcesCurrent_ = false;
  bool candidatesCurrent_ = false;
  long listBuilds_ = 0;
  std::uint32_t nextTag_ = 0;
  StepProfile* profile_ = nullptr;  ///< not state: not serialized, not hashed
  /// The threads of the step (not state either). Shared by copies of a World: a copy
  /// stepped while the original steps on another thread finds the pool busy and runs
  /// its loops inline (ThreadPool's defined behaviour), so that is safe, only slower.
  std::shared_ptr<ThreadPool> pool_;

  // Bodies, structure of arrays. Hot: kinematics and forces.
  std::vector<double> x_, y_, angle_, vx_, vy_, omega_;
  std::vector<double> fx_, fy_, torque_;
  std::vector<double> inverseMass_, inverseInertia_;
  // Cold: identity, mass, shape.
  std::vector<std::uint32_t> tag_;
  std::vector<std::uint32_t> indexOfTag_;  ///< tag -> storage index (kNoIndex when removed)
  std::vector<Motion> motion_;
  std::vector<double> mass_, inertia_, area_, radius_;
  std::vector<std::uint32_t> material_;  ///< index into the contact table
  std::vector<double> buildX_, buildY_;  ///< positions at the last candidate-list build
  std::vector<std::uint32_t> vertexBegin_, vertexCount_;
  std::vector<double> localVertexX_, localVertexY_;  ///< body frame, centroid at origin
  std::vector<double> worldVertexX_, worldVertexY_;

  // Candidate pairs sorted by key = (lower tag << 32) | higher tag. The key is not
  // stored: it is (tag_[pairA_[p]] << 32) | tag_[pairB_[p]], needed only by the list
  // rebuild, the hash and the file. The force record is: the gather reads it, and
  // computing it there again from the ContactInfo (same bits) made the gather 17 ns per
  // particle-step slower (6.6 -> 24 ns) to save its 32 bytes (bench/results/memory.md).
  // Per pair: 8 + 16 + 32 + 56 = 112 bytes.
  struct PairHistory {
    double spring;                ///< Cundall-Strack S (N)
    OverlapCache overlapCache{};  ///< the overlap kernel's memory of the pair (no physics)
  };
  struct PairResult {
    double forceX, forceY;  ///< force on A (N); B receives the opposite
    double torqueA, torqueB;
  };
  struct ContactInfo {
    /// Overlap area at the last evaluation (m^2), which the next one uses for dA/dt;
    /// 0 when not touching (then the rest is stale and unused).
    double area;
    Vec2 point, normal;
    double normalForce, tangentialForce;
  };
  std::uint64_t keyOfPair(std::size_t p) const;
  std::vector<std::uint32_t> pairA_, pairB_;  ///< storage indices of the lower and higher tag
  std::vector<PairHistory> pairHistory_;
  std::vector<PairResult> pairResult_;
  std::vector<ContactInfo> pairInfo_;
  // Each body's pairs in key order: entry = pair index << 1 | (1 if the body is B).
  std::vector<std::uint32_t> incidenceBegin_, incidence_;

  // Contact parameters per pair of materials, row-major, symmetric.
  std::uint32_t materialCount_ = 1;
  std::vector<ContactParams> contactTable_;

  // Energy ledger: off for the pullout. Per pair, in the pairs' order, apart from the
  // pair arrays above so that those keep their layout.
  bool energyLedgerOn_ = false;
  EnergyTotals energyTotals_;
  std::vector<PairEnergy> pairEnergy_;
  std::vector<PairStepWork> pairStepWork_;  ///< scratch of one step, not state

  // In a rank's domain only (world_domain.cpp): 1 for the rank's own grains, 0 for its
  // ghosts, walls and driven bodies, by storage index; empty in a whole world.
  std::vector<char> domainOwned_;

  // The list rebuild's buffers, given back after each build (it is rare, and peak
  // memory is what limits the size of a run).
  CellList cellList_;
  std::vector<std::uint64_t> newKeys_;
  std::vector<std::vector<std::uint64_t>> blockKeys_;  ///< each block's keys while the list is rebuilt
  std::vector<std::uint32_t> sourceOfPair_;            ///< new pair -> old pair with its history, or none
};

template <class Predicate>
void World::removeBodiesIf(Predicate remove) {
  std::vector<char> marked(tag_.size(), 0);
  for (std::size_t i = 0; i < tag_.size(); ++i) marked[i] = remove(tag_[i]) ? 1 : 0;
  removeMarked(marked);
}

}  // namespace polydem
