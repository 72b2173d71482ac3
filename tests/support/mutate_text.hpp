#pragma once
// Seeded byte mutations of a text, for the reader tests that feed damaged files to a parser (scenes, worlds,
// recordings): each edit erases, inserts or replaces one character at a random position.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "m2r/topology/errors.hpp"

namespace m2r::test {

/// Applies `edits` random edits to `text` at positions in [from, text.size() - 1 - keep_tail], characters from
/// `alphabet`, drawn from `rng` (the caller seeds it and prints the seed).
inline void mutateText(std::string& text, int edits, const std::string& alphabet, std::mt19937_64& rng,
                       std::size_t from = 0, std::size_t keep_tail = 0) {
  for (int e = 0; e < edits && text.size() > from + keep_tail; ++e) {
    const std::size_t pos = std::uniform_int_distribution<std::size_t>(from, text.size() - 1 - keep_tail)(rng);
    const char c = alphabet[std::uniform_int_distribution<std::size_t>(0, alphabet.size() - 1)(rng)];
    switch (rng() % 3) {
      case 0: text.erase(pos, 1); break;
      case 1: text.insert(pos, 1, c); break;
      default: text[pos] = c; break;
    }
  }
}


/// The in-tree fuzz of a reader: `trials` seeded mutations (1 to 4 edits each) of `texts`, each given to
/// `parse` (which returns the module count it read) under the name `source`: every mutation either loads
/// (more than 0 modules) or raises InputError naming `source`; anything else fails with the seed, the trial
/// and the text. Expects both outcomes more than 50 times.
inline void expectMutationsLoadOrRefuse(const std::vector<std::string>& texts, const std::string& alphabet,
                                        const std::string& source, std::uint64_t seed, int trials,
                                        const std::function<int(const std::string&)>& parse) {
  std::mt19937_64 rng(seed);
  int loaded = 0, refused = 0;
  for (int trial = 0; trial < trials; ++trial) {
    std::string t = texts[static_cast<std::size_t>(trial) % texts.size()];
    mutateText(t, 1 + trial % 4, alphabet, rng);
    try {
      EXPECT_GT(parse(t), 0) << "seed " << seed << " trial " << trial;
      ++loaded;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), source) << "seed " << seed << " trial " << trial << ": " << e.what();
      ++refused;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "seed " << seed << " trial " << trial << ": " << e.what() << "\n" << t;
    }
  }
  EXPECT_GT(loaded, 50);
  EXPECT_GT(refused, 50);
}

}  // namespace m2r::test
