#include "enumerate_io.hpp"

#include <filesystem>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <random>
#include <sstream>
#include <system_error>

#include "m2r/topology/errors.hpp"

namespace m2r::cli::enumerate {

namespace {

Json histogramJson(const std::map<int, std::uint64_t>& h) {
  Json j = Json::object();
  for (const auto& [k, v] : h) j[std::to_string(k)] = v;
  return j;
}

// A shard record's problem: "SOURCE: shard S: key 'KEY': WHY" (InputError).
[[noreturn]] void badRecord(const std::string& source, int shard, const std::string& key, const std::string& why) {
  throw InputError(source, 0, "shard " + std::to_string(shard) + ": key '" + key + "': " + why);
}

// A count: a JSON integer from 0 to 2^64-1 (not a float, not negative, not a string).
std::uint64_t countFrom(const Json& j, const std::string& key, const std::string& source, int shard) {
  if (!j.contains(key)) badRecord(source, shard, key, "missing");
  const Json& v = j.at(key);
  if (!v.is_number_unsigned()) badRecord(source, shard, key, "expected a non-negative integer (at most 2^64-1), got " + v.dump());
  return v.get<std::uint64_t>();
}

// `none_bin`: the bin "-1" is allowed too (required_mNm: configurations without a finite required rating).
std::map<int, std::uint64_t> histogramFrom(const Json& j, const std::string& key, const std::string& source, int shard,
                                           bool none_bin = false) {
  if (!j.contains(key) || !j.at(key).is_object()) badRecord(source, shard, key, "expected an object of counts");
  std::map<int, std::uint64_t> h;
  const Json& o = j.at(key);
  for (auto it = o.begin(); it != o.end(); ++it) {
    const std::string& k = it.key();
    const bool integer = (!k.empty() && k.size() <= 9 && k.find_first_not_of("0123456789") == std::string::npos) ||
                         (none_bin && k == "-1");
    if (!integer)
      badRecord(source, shard, key, std::string("expected bins named by non-negative integers") + (none_bin ? " or -1" : "") +
                                        ", got '" + k + "'");
    if (!it.value().is_number_unsigned())
      badRecord(source, shard, key + "." + k, "expected a non-negative integer (at most 2^64-1), got " + it.value().dump());
    h[std::stoi(k)] = it.value().get<std::uint64_t>();
  }
  return h;
}

// The hash that guards a shard record: of its JSON text without the "hash" key.
std::string recordHash(const Json& record) {
  Json j = record;
  j.erase("hash");
  return contentHash(j.dump());
}

Json notableJson(const std::optional<NotableAssembly>& n) {
  if (!n) return nullptr;
  return Json{{"slots", n->slots}, {"base", n->base}, {"base_symmetry", n->base_symmetry}, {"margin", n->margin}};
}

std::optional<NotableAssembly> notableFrom(const Json& j) {
  if (j.is_null()) return std::nullopt;
  NotableAssembly n;
  n.slots = j.at("slots").get<std::string>();
  n.base = j.at("base").get<int>();
  n.base_symmetry = j.at("base_symmetry").get<int>();
  n.margin = j.at("margin").get<double>();
  return n;
}

}  // namespace

Json shardToJson(const ShardResult& r) {
  Json j;
  j["descriptions"] = r.counts.descriptions;
  j["collision_free"] = r.counts.collision_free;
  j["non_isomorphic"] = r.counts.non_isomorphic;
  j["feasible"] = r.counts.feasible;
  j["rings"] = r.counts.rings;
  j["feasible_rings"] = r.counts.feasible_rings;
  j["static_checks"] = r.static_checks;
  j["screen_mismatches"] = r.screen_mismatches;
  j["attitudes"] = r.attitudes;
  j["lp_calls"] = r.lp_calls;
  j["screened_unstable"] = r.screened_unstable;
  j["screened_exact"] = r.screened_exact;
  j["screened_bound"] = r.screened_bound;
  j["screened_ambiguous"] = r.screened_ambiguous;
  j["dof"] = histogramJson(r.stats.dof);
  j["branches"] = histogramJson(r.stats.branches);
  j["depth"] = histogramJson(r.stats.depth);
  j["margin_percent"] = histogramJson(r.stats.margin_percent);
  j["required_mNm"] = histogramJson(r.stats.required_mNm);
  j["best"] = notableJson(r.stats.best);
  j["worst"] = notableJson(r.stats.worst);
  j["hash"] = recordHash(j);
  return j;
}

ShardResult shardFromJson(const Json& j, const std::string& source, int shard) {
  if (!j.is_object()) throw InputError(source, 0, "shard " + std::to_string(shard) + ": expected a shard record (an object)");
  // The hash first: any edit of a record (a count, a bin, a margin) is refused, whatever it changed.
  if (!j.contains("hash") || !j["hash"].is_string()) badRecord(source, shard, "hash", "missing (expected the record's content hash)");
  const std::string expected = recordHash(j);
  if (j["hash"].get<std::string>() != expected)
    badRecord(source, shard, "hash", "the record does not match its content hash (it was edited or damaged): recorded " +
                                         j["hash"].dump() + ", its content gives \"" + expected + "\"");
  ShardResult r;
  r.counts.descriptions = countFrom(j, "descriptions", source, shard);
  r.counts.collision_free = countFrom(j, "collision_free", source, shard);
  r.counts.non_isomorphic = countFrom(j, "non_isomorphic", source, shard);
  r.counts.feasible = countFrom(j, "feasible", source, shard);
  r.counts.rings = countFrom(j, "rings", source, shard);
  r.counts.feasible_rings = countFrom(j, "feasible_rings", source, shard);
  r.static_checks = countFrom(j, "static_checks", source, shard);
  r.screen_mismatches = countFrom(j, "screen_mismatches", source, shard);
  r.attitudes = countFrom(j, "attitudes", source, shard);
  r.lp_calls = countFrom(j, "lp_calls", source, shard);
  r.screened_unstable = countFrom(j, "screened_unstable", source, shard);
  r.screened_exact = countFrom(j, "screened_exact", source, shard);
  r.screened_bound = countFrom(j, "screened_bound", source, shard);
  r.screened_ambiguous = countFrom(j, "screened_ambiguous", source, shard);
  // Each level keeps some of the one before; every ring is counted from a collision-free tree.
  auto atMost = [&](const char* key, std::uint64_t v, const char* bound_key, std::uint64_t bound) {
    if (v > bound)
      badRecord(source, shard, key, "expected at most " + std::string(bound_key) + " (" + std::to_string(bound) + "), got " + std::to_string(v));
  };
  atMost("collision_free", r.counts.collision_free, "descriptions", r.counts.descriptions);
  atMost("non_isomorphic", r.counts.non_isomorphic, "collision_free", r.counts.collision_free);
  atMost("feasible", r.counts.feasible, "non_isomorphic", r.counts.non_isomorphic);
  atMost("rings", r.counts.rings, "collision_free", r.counts.collision_free);
  atMost("feasible_rings", r.counts.feasible_rings, "rings", r.counts.rings);
  r.stats.dof = histogramFrom(j, "dof", source, shard);
  r.stats.branches = histogramFrom(j, "branches", source, shard);
  r.stats.depth = histogramFrom(j, "depth", source, shard);
  r.stats.margin_percent = histogramFrom(j, "margin_percent", source, shard);
  r.stats.required_mNm = histogramFrom(j, "required_mNm", source, shard, true);
  for (const std::string key : {"best", "worst"}) {
    if (!j.contains(key)) badRecord(source, shard, key, "missing");
    try {
      (key == "best" ? r.stats.best : r.stats.worst) = notableFrom(j.at(key));
    } catch (const nlohmann::json::exception& e) {
      badRecord(source, shard, key, std::string("expected null or {slots, base, base_symmetry, margin}: ") + e.what());
    }
  }
  return r;
}

Json summaryJson(const RunSummary& s) {
  const EnumerationCounts& c = s.result.counts;
  auto at = [&](EnumerationLevel l, std::uint64_t v) -> Json {
    if (static_cast<int>(s.level) < static_cast<int>(l)) return nullptr;
    return v;
  };
  Json j;
  j["modules"] = s.modules;
  j["descriptions"] = c.descriptions;
  j["collision_free"] = at(EnumerationLevel::CollisionFree, c.collision_free);
  j["non_isomorphic"] = at(EnumerationLevel::NonIsomorphic, c.non_isomorphic);
  j["feasible"] = at(EnumerationLevel::Feasible, c.feasible);
  j["rings"] = at(EnumerationLevel::NonIsomorphic, c.rings);
  j["seconds"] = s.seconds;
  j["level"] = levelName(s.level);
  const bool feasible = s.level == EnumerationLevel::Feasible;
  j["load_case"] = feasible ? Json(loadCaseName(s.load_case)) : Json(nullptr);
  // Rings are judged in the floor load case only.
  j["feasible_rings"] = feasible && s.load_case == LoadCase::Floor ? Json(c.feasible_rings) : Json(nullptr);
  j["module_type"] = s.module_type;
  j["symmetry_group_order"] = s.symmetry_order;
  j["shards"] = s.shards;
  j["threads"] = s.threads;
  j["ranks"] = s.ranks;
  if (feasible) {
    j["static_checks"] = s.result.static_checks;
    j["screen_mismatches"] = s.result.screen_mismatches;
    if (s.load_case != LoadCase::Cantilever) {
      j["attitudes"] = s.result.attitudes;
      j["lp_calls"] = s.result.lp_calls;
      j["screened_unstable"] = s.result.screened_unstable;
      j["screened_exact"] = s.result.screened_exact;
      j["screened_bound"] = s.result.screened_bound;
      j["screened_ambiguous"] = s.result.screened_ambiguous;
      j["exact_load_ratios"] = s.exact_load_ratio;
    }
    j["best"] = notableJson(s.result.stats.best);
    j["worst"] = notableJson(s.result.stats.worst);
  }
  return j;
}

std::string contentHash(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  std::ostringstream os;
  os << "fnv1a64:" << std::hex << std::setw(16) << std::setfill('0') << h;
  return os.str();
}

std::string readFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot read the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

namespace {
constexpr int kCheckpointVersion = 4;  // 3: each shard record carries its content hash; 4: load cases
}  // namespace

Checkpoint::Checkpoint(std::string path, Json identity, int total_shards)
    : path_(std::move(path)), identity_(std::move(identity)), total_(total_shards) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path_, ec);
  if (st.type() == fs::file_type::not_found) return;
  if (ec) throw InputError(path_, 0, "cannot use the checkpoint path: " + ec.message());
  if (st.type() != fs::file_type::regular) throw InputError(path_, 0, "the checkpoint path exists and is not a regular file");
  std::ifstream in(path_);
  if (!in) throw InputError(path_, 0, "cannot read the checkpoint file");
  Json j;
  try {
    j = Json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path_, 0, std::string("not a checkpoint (JSON syntax: ") + e.what() + ")");
  }
  if (!j.is_object() || j.value("format", "") != "m2r-enumeration-checkpoint")
    throw InputError(path_, 0, "not an m2r enumeration checkpoint (expected \"format\": \"m2r-enumeration-checkpoint\")");
  if (!j.contains("version") || j["version"] != kCheckpointVersion || !j.contains("run") || !j["run"].is_object())
    throw InputError(path_, 0, "the checkpoint belongs to another run: it was written in checkpoint format version " +
                                   (j.contains("version") ? j["version"].dump() : std::string("?")) + ", this m2r writes version " +
                                   std::to_string(kCheckpointVersion) + " (delete it or use another --checkpoint)");
  const Json& theirs = j["run"];
  for (auto it = identity_.begin(); it != identity_.end(); ++it) {
    const Json their = theirs.contains(it.key()) ? theirs[it.key()] : Json(nullptr);
    if (their != it.value())
      throw InputError(path_, 0, "the checkpoint belongs to another run: its " + it.key() + " is " + their.dump() +
                                     ", this run's is " + it.value().dump() + " (delete it or use another --checkpoint)");
  }
  if (!j.contains("done") || !j["done"].is_object()) throw InputError(path_, 0, "checkpoint without \"done\"");
  if (j.contains("list") && j["list"].is_string()) list_hash_ = j["list"].get<std::string>();
  for (auto it = j["done"].begin(); it != j["done"].end(); ++it) {
    int shard = -1;
    try {
      shard = std::stoi(it.key());
    } catch (const std::exception&) {
      shard = -1;
    }
    if (shard < 0 || shard >= total_) throw InputError(path_, 0, "checkpoint names shard '" + it.key() + "', out of range");
    results_[shard] = shardFromJson(it.value(), path_, shard);
  }
}

void Checkpoint::save() const {
  Json j;
  j["format"] = "m2r-enumeration-checkpoint";
  j["version"] = kCheckpointVersion;
  j["run"] = identity_;
  j["shards"] = total_;
  j["done_count"] = results_.size();
  Json done = Json::object();
  for (const auto& [shard, r] : results_) done[std::to_string(shard)] = shardToJson(r);
  j["done"] = done;
  if (!list_hash_.empty()) j["list"] = list_hash_;
  writeFileAtomic(path_, j.dump() + "\n");
}

void writeListPart(const std::string& path, const std::vector<FoundAssembly>& found) {
  std::string text;
  for (const FoundAssembly& f : found) text += assemblyToJson(f.assembly) + "\n";
  writeFileAtomic(path, text);
}

void writeRequiredPart(const std::string& path, int modules, LoadCase load_case, const std::vector<RequiredTorque>& rows) {
  std::ostringstream os;
  os.precision(17);
  for (const RequiredTorque& r : rows) {
    os << modules << ',' << (r.ring ? "ring" : "tree") << ',' << r.slots << ',' << loadCaseName(load_case) << ',';
    if (std::isfinite(r.load_ratio)) {
      os << r.load_ratio << ',' << r.load_ratio * r.rating;
    } else {
      os << "inf,inf";
    }
    os << ',' << r.rating << ',';
    if (r.base >= 0) os << 'm' << r.base + 1;
    os << ',' << r.base_symmetry << ',' << (r.stable ? "true" : "false") << '\n';
  }
  writeFileAtomic(path, os.str());
}

void concatenateParts(const std::vector<std::string>& parts, const std::string& out) {
  concatenateParts(parts, out, "");
}

void concatenateParts(const std::vector<std::string>& parts, const std::string& out, const std::string& header) {
  writeFileAtomic(out, [&parts, &header](std::ostream& o) {
    o << header;
    for (const std::string& p : parts) {
      std::ifstream in(p, std::ios::binary);
      if (!in) throw InputError(p, 0, "list part file is missing");
      if (in.peek() != std::ifstream::traits_type::eof()) o << in.rdbuf();
    }
  });
}

}  // namespace m2r::cli::enumerate
