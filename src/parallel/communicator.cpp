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

namespace polydem {
namespace {

#if POLYDEM_MPI
// Tags of the point-to-point messages: messages of one tag between two ranks arrive in
// the order they were sent (MPI's non-overtaking rule), and the two calls below never
// mix theirs.
constexpr int kPartnerTag = 7301;
constexpr int kSparseTag = 7302;

int countOfBuffer(std::size_t bytes) {
  if (bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::length_error("an MPI message above 2 GiB");
  return static_cast<int>(bytes);
}
#endif

}  // namespace

std::vector<std::vector<char>> exchangeWithPartners(const Communicator& comm,
                                                    const std::vector<int>& partners,
                                                    const std::vector<std::vector<char>>& out) {
  if (out.size() != partners.size())
    throw std::invalid_argument("exchangeWithPartners needs one buffer per partner");
  std::vector<std::vector<char>> in(partners.size());
  if (!comm.distributed()) {
    for (std::size_t k = 0; k < partners.size(); ++k)
      in[k] = out[k];  // a world of one: its partner is itself
    return in;
  }
#if POLYDEM_MPI
  std::vector<MPI_Request> sends(partners.size());
  for (std::size_t k = 0; k < partners.size(); ++k)
    MPI_Isend(out[k].data(), countOfBuffer(out[k].size()), MPI_BYTE, partners[k], kPartnerTag,
              mpiOf(comm.isGroup()), &sends[k]);
  for (std::size_t k = 0; k < partners.size(); ++k) {
    MPI_Status status;
    MPI_Probe(partners[k], kPartnerTag, mpiOf(comm.isGroup()), &status);
    int count = 0;
    MPI_Get_count(&status, MPI_BYTE, &count);
    in[k].resize(static_cast<std::size_t>(count));
    MPI_Recv(in[k].data(), count, MPI_BYTE, partners[k], kPartnerTag, mpiOf(comm.isGroup()),
             MPI_STATUS_IGNORE);
  }
  MPI_Waitall(static_cast<int>(sends.size()), sends.data(), MPI_STATUSES_IGNORE);
#endif
  return in;
}

std::vector<std::vector<char>> sparseAllToAll(const Communicator& comm,
                                              const std::vector<std::vector<char>>& out) {
  if (!comm.distributed()) return out;
  const auto ranks = static_cast<std::size_t>(comm.size());
  if (out.size() != ranks) throw std::invalid_argument("sparseAllToAll needs one buffer per rank");
  std::vector<std::vector<char>> in(ranks);
#if POLYDEM_MPI
  const auto me = static_cast<std::size_t>(comm.rank());
  std::vector<std::uint64_t> sendSizes(ranks), receiveSizes(ranks);
  for (std::size_t r = 0; r < ranks; ++r) sendSizes[r] = r == me ? 0 : out[r].size();
  MPI_Alltoall(sendSizes.data(), 1, MPI_UINT64_T, receiveSizes.data(), 1, MPI_UINT64_T,
               mpiOf(comm.isGroup()));
  std::vector<MPI_Request> requests;
  requests.reserve(2 * ranks);
  for (std::size_t r = 0; r < ranks; ++r) {
    if (receiveSizes[r] == 0) continue;
    in[r].resize(receiveSizes[r]);
    requests.emplace_back();
    MPI_Irecv(in[r].data(), countOfBuffer(in[r].size()), MPI_BYTE, static_cast<int>(r), kSparseTag,
              mpiOf(comm.isGroup()), &requests.back());
  }
  for (std::size_t r = 0; r < ranks; ++r) {
    if (sendSizes[r] == 0) continue;
    requests.emplace_back();
    MPI_Isend(out[r].data(), countOfBuffer(out[r].size()), MPI_BYTE, static_cast<int>(r), kSparseTag,
              mpiOf(comm.isGroup()), &requests.back());
  }
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  in[me] = out[me];
#endif
  return in;
}

}  // namespace polydem
