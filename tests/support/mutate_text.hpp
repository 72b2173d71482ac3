#pragma once
// Seeded byte mutations of a text, for the reader tests that feed damaged files to a parser (scenes, worlds,
// recordings): each edit erases, inserts or replaces one character at a random position.
#include <cstddef>
#include <random>
#include <string>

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

}  // namespace m2r::test
