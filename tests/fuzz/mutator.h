// A seeded mutator for the fuzz suite: hostile variants of a valid file, the kinds of damage a
// careful user's bad files have (issue 18): bit flips, truncation, huge counts, NaN / inf /
// overflowing numbers, wrong columns, CRLF line ends, empty files, and combinations of them.
#pragma once

#include <algorithm>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace sdslam::fuzz {

class Mutator {
 public:
  explicit Mutator(uint64_t seed) : rng_(seed) {}

  // One hostile variant of `input`: 1 to 3 damages.
  std::string Mutate(const std::string& input) {
    std::string s = input;
    const int n = 1 + Pick(3);
    for (int i = 0; i < n; ++i) MutateOnce(&s);
    return s;
  }

 private:
  int Pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  size_t Pos(const std::string& s) { return s.empty() ? 0 : rng_() % s.size(); }

  // The numbers and words that have broken readers.
  const std::string& Token() {
    static const std::vector<std::string> tokens = {"nan",
                                                    "-nan",
                                                    "inf",
                                                    "-inf",
                                                    ".inf",
                                                    ".nan",
                                                    "1e999",
                                                    "-1e999",
                                                    "1e308",
                                                    "1e57",
                                                    "-1",
                                                    "0",
                                                    "-0",
                                                    "2147483648",
                                                    "4294967296",
                                                    "2000000000",
                                                    "99999999999999999999999",
                                                    "-2147483649",
                                                    "1e-300",
                                                    "0x10",
                                                    "",
                                                    " ",
                                                    ",",
                                                    ",,",
                                                    "\"",
                                                    "'",
                                                    "#",
                                                    ":",
                                                    "[",
                                                    "{",
                                                    "\t",
                                                    "\r",
                                                    "\r\n",
                                                    std::string(1, '\0'),
                                                    "\xff\xfe",
                                                    "end_header",
                                                    "element vertex 2000000000",
                                                    "property list uchar int x",
                                                    "3 0 1 2",
                                                    "%YAML:1.0",
                                                    "---",
                                                    "~",
                                                    "null",
                                                    "true",
                                                    std::string(300, '9')};
    return tokens[Pick(static_cast<int>(tokens.size()))];
  }

  // Replaces a whole number (or word) of the text, so that damage lands where parsers look.
  void ReplaceToken(std::string* s) {
    if (s->empty()) {
      *s = Token();
      return;
    }
    size_t p = Pos(*s);
    auto is_word = [](char c) {
      return (c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+' || c == 'e' ||
             (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
    };
    while (p < s->size() && !is_word((*s)[p])) ++p;
    if (p >= s->size()) return;
    size_t b = p, e = p;
    while (b > 0 && is_word((*s)[b - 1])) --b;
    while (e < s->size() && is_word((*s)[e])) ++e;
    s->replace(b, e - b, Token());
  }

  void MutateOnce(std::string* s) {
    switch (Pick(12)) {
      case 0:  // bit flip
        if (!s->empty()) (*s)[Pos(*s)] ^= static_cast<char>(1 << Pick(8));
        break;
      case 1:  // random byte
        if (!s->empty()) (*s)[Pos(*s)] = static_cast<char>(rng_());
        break;
      case 2:  // truncation
        s->resize(Pos(*s));
        break;
      case 3:  // delete a range
        if (!s->empty()) {
          const size_t p = Pos(*s);
          s->erase(p, 1 + rng_() % std::min<size_t>(64, s->size() - p));
        }
        break;
      case 4:  // duplicate a range (repeated lines, duplicate frames)
        if (!s->empty()) {
          const size_t p = Pos(*s);
          const std::string piece = s->substr(p, 1 + rng_() % 128);
          s->insert(Pos(*s), piece);
        }
        break;
      case 5:
      case 6:
      case 7:  // a hostile number or word where a number was
        ReplaceToken(s);
        break;
      case 8:  // CRLF line ends
        for (size_t i = 0; i < s->size(); ++i)
          if ((*s)[i] == '\n' && (i == 0 || (*s)[i - 1] != '\r')) s->insert(i++, 1, '\r');
        break;
      case 9: {  // a column too many or too few: insert or delete a separator
        const size_t p = s->find_first_of(",: ", Pos(*s));
        if (p == std::string::npos) break;
        if (Pick(2))
          s->erase(p, 1);
        else
          s->insert(p, 1, (*s)[p]);
        break;
      }
      case 10:  // empty file
        if (Pick(4) == 0) s->clear();
        break;
      case 11:  // swap two lines
      {
        const size_t a = s->find('\n', Pos(*s)), b = s->find('\n', Pos(*s));
        if (a == std::string::npos || b == std::string::npos || a == b) break;
        const size_t lo = std::min(a, b), hi = std::max(a, b);
        const size_t lo_end = s->find('\n', lo + 1), hi_end = s->find('\n', hi + 1);
        if (lo_end == std::string::npos || hi_end == std::string::npos || lo_end > hi) break;
        const std::string l1 = s->substr(lo + 1, lo_end - lo - 1),
                          l2 = s->substr(hi + 1, hi_end - hi - 1);
        s->replace(hi + 1, l2.size(), l1);
        s->replace(lo + 1, l1.size(), l2);
        break;
      }
    }
  }

  std::mt19937_64 rng_;
};

}  // namespace sdslam::fuzz
