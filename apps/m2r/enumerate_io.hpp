#pragma once
// `m2r enumerate`'s files and messages: shard results as JSON (checkpoints, MPI), the result JSON of the
// contract, checkpoints, list part files. Only the apps layer writes files.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "m2r/topology/enumeration.hpp"

namespace m2r::cli::enumerate {

/// A shard result without its found assemblies (those go to list part files), as JSON and back. The record
/// carries "hash", the content hash of the rest of it. shardFromJson refuses (InputError "SOURCE: shard S:
/// key 'K': ...") a record whose hash does not match, a count that is not an integer in 0..2^64-1, and
/// counts out of order (feasible <= non_isomorphic <= collision_free <= descriptions, rings <= collision_free).
Json shardToJson(const ShardResult& r);
ShardResult shardFromJson(const Json& j, const std::string& source, int shard);

/// The result of one run (one n) as the command prints it: the contract keys first, in the order of
/// docs/enumeration.md §8, null for levels that were not computed, then run information.
struct RunSummary {
  int modules = 0;
  EnumerationLevel level = EnumerationLevel::Feasible;
  LoadCase load_case = LoadCase::Floor;  ///< of level feasible
  bool exact_load_ratio = true;          ///< floor/motion: the run found every exact s* (margins, curves)
  ShardResult result;   ///< merged, prelude included
  double seconds = 0;
  int shards = 0;
  int threads = 1;
  int ranks = 1;
  int symmetry_order = 1;
  std::string module_type;
};
Json summaryJson(const RunSummary& s);

/// A stable hash of a text (FNV-1a, 64 bits, hexadecimal): identifies a module file's content.
std::string contentHash(const std::string& bytes);
/// The bytes of a file (InputError naming it if it cannot be read).
std::string readFileBytes(const std::string& path);

/// Checkpoint of one process: which shards are done and their results. Written atomically.
class Checkpoint {
 public:
  /// Loads `path` if it exists; otherwise starts empty. `identity` is an object of strings that says what
  /// made the shards (m2r version, module file content, request and shard plan, load case, rank): a
  /// checkpoint whose identity differs in any key is refused with InputError naming the key and both
  /// values, as is one that is unreadable or not a checkpoint.
  Checkpoint(std::string path, Json identity, int total_shards);
  const std::string& path() const { return path_; }
  bool done(int shard) const { return results_.count(shard) != 0; }
  const std::map<int, ShardResult>& results() const { return results_; }
  void add(int shard, const ShardResult& r) { results_[shard] = r; }
  void forget(int shard) { results_.erase(shard); }
  /// Content hash of the list a finished run wrote from these shards ("" when none was written).
  const std::string& listHash() const { return list_hash_; }
  void setListHash(std::string hash) { list_hash_ = std::move(hash); }
  /// Writes the file (temp file + rename).
  void save() const;

 private:
  std::string path_;
  Json identity_;
  std::string list_hash_;
  int total_ = 0;
  std::map<int, ShardResult> results_;
};

/// One list part file (one assembly per line, assembly JSON) written atomically.
void writeListPart(const std::string& path, const std::vector<FoundAssembly>& found);
/// Concatenates part files in order into `out` through a temporary file and a rename.
void concatenateParts(const std::vector<std::string>& parts, const std::string& out);
/// Same, with `header` first.
void concatenateParts(const std::vector<std::string>& parts, const std::string& out, const std::string& header);

/// The header line of the --required-torque CSV (docs/enumeration.md §5.4).
inline constexpr const char* kRequiredTorqueHeader =
    "modules,kind,slots,load_case,load_ratio,required_Nm,rating_Nm,best_base,base_symmetry,stable\n";
/// One part of the --required-torque CSV (rows without the header) written atomically.
void writeRequiredPart(const std::string& path, int modules, LoadCase load_case, const std::vector<RequiredTorque>& rows);

}  // namespace m2r::cli::enumerate
