#include "parallel/communicator.hpp"

#include <cstdlib>
#include <limits>
#include <stdexcept>

#if POLYDEM_MPI
#include <mpi.h>
#endif

namespace polydem {
namespace {

#if POLYDEM_MPI
int countOf(std::size_t bytes) {
  if (bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::length_error("an MPI message above 2 GiB");
  return static_cast<int>(bytes);
}

/// Open MPI's launcher sets this in every process it starts; a plain start has none.
bool startedByMpirun() { return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr; }

/// This process's group after Communicator::splitIntoGroups.
MPI_Comm groupComm = MPI_COMM_NULL;
MPI_Comm mpiOf(bool group) { return group ? groupComm : MPI_COMM_WORLD; }
#endif

/// Every rank of mpirun; instance() is the same until a split.
Communicator worldCommunicator;

}  // namespace

Communicator& Communicator::instance() {
  static Communicator communicator;
  return communicator;
}

void Communicator::initialize([[maybe_unused]] int& argc, [[maybe_unused]] char**& argv) {
#if POLYDEM_MPI
  Communicator& c = instance();
  if (c.initialized_ || !startedByMpirun()) return;
  MPI_Init(&argc, &argv);
  c.initialized_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &c.rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &c.size_);
  worldCommunicator = c;
#endif
}

void Communicator::finalize() {
#if POLYDEM_MPI
  Communicator& c = instance();
  if (!c.initialized_) return;
  if (groupComm != MPI_COMM_NULL) MPI_Comm_free(&groupComm);
  MPI_Finalize();
  c.initialized_ = false;
#endif
}

void Communicator::abort(int status) {
#if POLYDEM_MPI
  if (instance().initialized_) MPI_Abort(MPI_COMM_WORLD, status);
#endif
  std::exit(status);
}

const Communicator& Communicator::world() { return worldCommunicator; }

int Communicator::splitIntoGroups(int ranksPerGroup) {
  const int worldSize = worldCommunicator.size_;
  if (ranksPerGroup < 1 || worldSize % ranksPerGroup != 0)
    throw std::invalid_argument("groups of ranks that do not divide the ranks of mpirun");
  const int group = worldCommunicator.rank_ / ranksPerGroup;
#if POLYDEM_MPI
  Communicator& c = instance();
  if (c.initialized_ && !c.group_) {
    MPI_Comm_split(MPI_COMM_WORLD, group, worldCommunicator.rank_, &groupComm);
    MPI_Comm_rank(groupComm, &c.rank_);
    MPI_Comm_size(groupComm, &c.size_);
    c.group_ = true;
  }
#endif
  return group;
}

void Communicator::broadcast([[maybe_unused]] std::vector<char>& bytes) const {
#if POLYDEM_MPI
  if (!distributed()) return;
  std::uint64_t size = bytes.size();
  MPI_Bcast(&size, 1, MPI_UINT64_T, 0, mpiOf(group_));
  bytes.resize(size);
  MPI_Bcast(bytes.data(), countOf(size), MPI_BYTE, 0, mpiOf(group_));
#endif
}

std::vector<std::vector<char>> Communicator::allGather(const std::vector<char>& mine) const {
  if (!distributed()) return {mine};
  std::vector<std::vector<char>> all(static_cast<std::size_t>(size_));
#if POLYDEM_MPI
  const int count = countOf(mine.size());
  std::vector<int> counts(all.size()), offsets(all.size());
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, mpiOf(group_));
  std::size_t total = 0;
  for (std::size_t r = 0; r < all.size(); ++r) offsets[r] = countOf(total), total += counts[r];
  std::vector<char> joined(total);
  MPI_Allgatherv(mine.data(), count, MPI_BYTE, joined.data(), counts.data(), offsets.data(), MPI_BYTE,
                 mpiOf(group_));
  for (std::size_t r = 0; r < all.size(); ++r)
    all[r].assign(joined.begin() + offsets[r], joined.begin() + offsets[r] + counts[r]);
#endif
  return all;
}

std::vector<std::vector<char>> Communicator::gatherToRoot(const std::vector<char>& mine) const {
  if (!distributed()) return {mine};
  std::vector<std::vector<char>> all;
#if POLYDEM_MPI
  const auto ranks = static_cast<std::size_t>(size_);
  const int count = countOf(mine.size());
  std::vector<int> counts(ranks), offsets(ranks);
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, mpiOf(group_));
  std::size_t total = 0;
  for (std::size_t r = 0; r < ranks; ++r) offsets[r] = countOf(total), total += counts[r];
  std::vector<char> joined(isRoot() ? total : 0);
  MPI_Gatherv(mine.data(), count, MPI_BYTE, joined.data(), counts.data(), offsets.data(), MPI_BYTE, 0,
              mpiOf(group_));
  if (isRoot()) {
    all.resize(ranks);
    for (std::size_t r = 0; r < ranks; ++r)
      all[r].assign(joined.begin() + offsets[r], joined.begin() + offsets[r] + counts[r]);
  }
#endif
  return all;
}

std::vector<std::vector<char>> Communicator::allToAll(const std::vector<std::vector<char>>& out) const {
  if (!distributed()) return out;
  const auto ranks = static_cast<std::size_t>(size_);
  if (out.size() != ranks) throw std::invalid_argument("allToAll needs one buffer per rank");
  std::vector<std::vector<char>> in(ranks);
#if POLYDEM_MPI
  std::vector<int> sendCounts(ranks), sendOffsets(ranks), recvCounts(ranks), recvOffsets(ranks);
  std::vector<char> joined;
  for (std::size_t r = 0; r < ranks; ++r) {
    sendOffsets[r] = countOf(joined.size());
    sendCounts[r] = countOf(out[r].size());
    joined.insert(joined.end(), out[r].begin(), out[r].end());
  }
  MPI_Alltoall(sendCounts.data(), 1, MPI_INT, recvCounts.data(), 1, MPI_INT, mpiOf(group_));
  std::size_t total = 0;
  for (std::size_t r = 0; r < ranks; ++r) recvOffsets[r] = countOf(total), total += recvCounts[r];
  std::vector<char> received(total);
  MPI_Alltoallv(joined.data(), sendCounts.data(), sendOffsets.data(), MPI_BYTE, received.data(),
                recvCounts.data(), recvOffsets.data(), MPI_BYTE, mpiOf(group_));
  for (std::size_t r = 0; r < ranks; ++r)
    in[r].assign(received.begin() + recvOffsets[r], received.begin() + recvOffsets[r] + recvCounts[r]);
#endif
  return in;
}

bool Communicator::any(bool mine) const {
  if (!distributed()) return mine;
  int flag = mine ? 1 : 0;
#if POLYDEM_MPI
  MPI_Allreduce(MPI_IN_PLACE, &flag, 1, MPI_INT, MPI_LOR, mpiOf(group_));
#endif
  return flag != 0;
}

}  // namespace polydem
