// Token- and declaration-level mutations of spec text for the structure-aware fuzz target.
#include "fuzz/spec_mutator.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <vector>

#include <rewardc/rng.hpp>

#include "tests/support/spec_generator.hpp"

namespace rewardc::fuzz {

namespace {

// SplitMix64: the mutation must be a function of libFuzzer's seed alone, so that a run can be
// reproduced.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : mix_(seed) {}
  std::uint64_t next() { return mix_.next(); }
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }
  template <typename T>
  const T& pick(const std::vector<T>& items) {
    return items[below(items.size())];
  }

 private:
  rewardc::SplitMix64 mix_;
};

enum class TokenKind { word, number, symbol, space };

struct Token {
  TokenKind kind;
  std::string text;
};

bool is_word_start(char c) {
  return std::isalpha(static_cast<unsigned char>(c)) || c == '_';
}
bool is_word_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
}
bool is_digit(char c) {
  return std::isdigit(static_cast<unsigned char>(c)) != 0;
}

// A rough lexer: words, numbers (with fraction and exponent), two-character operators,
// single symbols, and runs of white space and comments kept as they are.
std::vector<Token> tokenize(const std::string& text) {
  std::vector<Token> tokens;
  std::size_t i = 0;
  while (i < text.size()) {
    std::size_t start = i;
    char c = text[i];
    TokenKind kind = TokenKind::symbol;
    if (is_word_start(c)) {
      kind = TokenKind::word;
      while (i < text.size() && is_word_char(text[i])) {
        ++i;
      }
    } else if (is_digit(c)) {
      kind = TokenKind::number;
      while (i < text.size() && is_digit(text[i])) {
        ++i;
      }
      if (i + 1 < text.size() && text[i] == '.' && is_digit(text[i + 1])) {
        ++i;
        while (i < text.size() && is_digit(text[i])) {
          ++i;
        }
      }
      if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
        std::size_t j = i + 1;
        if (j < text.size() && (text[j] == '+' || text[j] == '-')) {
          ++j;
        }
        if (j < text.size() && is_digit(text[j])) {
          i = j;
          while (i < text.size() && is_digit(text[i])) {
            ++i;
          }
        }
      }
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      kind = TokenKind::space;
      while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) {
        ++i;
      }
    } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '/') {
      kind = TokenKind::space;
      while (i < text.size() && text[i] != '\n') {
        ++i;
      }
    } else {
      static const char* const pairs[] = {"==", "!=", "<=", ">=", ".."};
      i += 1;
      for (const char* pair : pairs) {
        if (text.compare(start, 2, pair) == 0) {
          i = start + 2;
        }
      }
    }
    tokens.push_back({kind, text.substr(start, i - start)});
  }
  return tokens;
}

std::string join(const std::vector<Token>& tokens) {
  std::string text;
  for (const Token& t : tokens) {
    text += t.text;
  }
  return text;
}

// Declarations end at ';'. Whatever follows the last ';' is a declaration too.
std::vector<std::string> split_declarations(const std::string& text) {
  std::vector<std::string> declarations;
  std::size_t start = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == ';') {
      declarations.push_back(text.substr(start, i + 1 - start));
      start = i + 1;
    }
  }
  if (start < text.size()) {
    declarations.push_back(text.substr(start));
  }
  return declarations;
}

std::string join_declarations(const std::vector<std::string>& declarations) {
  std::string text;
  for (const std::string& d : declarations) {
    text += d;
  }
  return text;
}

// Numbers at the edges of the resolver's limits and of the integer and double types.
const std::vector<std::string> boundary_numbers = {
    "0",          "1",          "2",       "3",        "7",        "10",
    "64",         "65",         "255",     "256",      "1000",     "65536",
    "1048575",    "1048576",    "1048577", "16777216", "16777217", "2147483647",
    "2147483648", "4294967296", "1e9",     "1e18",     "1e308",    "1e309",
    "0.5",        "0.1",        "1e-9",    "1e-320",   "2.5e3",    "9007199254740993"};

// Tokens of the language, to insert where a token boundary is.
const std::vector<std::string> language_tokens = {
    "task",  "const", "sensor", "action", "let",  "reward", "bool", "static", "latched", "depends",
    "on",    "if",    "then",   "elif",   "else", "sum",    "and",  "or",     "not",     "true",
    "false", "min",   "max",    "abs",    "(",    ")",      "[",    "]",      "{",       "}",
    ",",     ";",     ":",      "=",      "==",   "!=",     "<",    "<=",     ">",       ">=",
    "+",     "-",     "*",      "/",      "..",   " ",      "i",    "j",      "N",       "x"};

// Wrappers that nest an expression one level more, and fragments that make a spec bigger.
const std::vector<std::string> expression_fragments = {
    " + 1", " * 2", " / 3", " - x", " + sum(k : 0 .. 3) 1", " and true", " or false", " == 0"};

std::string mutate_tokens(const std::string& text, Rng& rng) {
  std::vector<Token> tokens = tokenize(text);
  if (tokens.empty()) {
    return text;
  }
  std::vector<std::size_t> numbers;
  std::vector<std::size_t> words;
  std::vector<std::string> names;
  std::vector<std::size_t> solid;  // tokens that are not white space
  for (std::size_t k = 0; k < tokens.size(); ++k) {
    switch (tokens[k].kind) {
      case TokenKind::number:
        numbers.push_back(k);
        break;
      case TokenKind::word:
        words.push_back(k);
        names.push_back(tokens[k].text);
        break;
      default:
        break;
    }
    if (tokens[k].kind != TokenKind::space) {
      solid.push_back(k);
    }
  }
  switch (rng.below(7)) {
    case 0:
      if (!numbers.empty()) {
        tokens[rng.pick(numbers)].text = rng.pick(boundary_numbers);
        break;
      }
      [[fallthrough]];
    case 1:
      if (!words.empty()) {
        tokens[rng.pick(words)].text = rng.pick(names);
        break;
      }
      [[fallthrough]];
    case 2: {
      std::size_t at = rng.below(tokens.size() + 1);
      tokens.insert(tokens.begin() + static_cast<std::ptrdiff_t>(at),
                    {TokenKind::symbol, rng.pick(language_tokens)});
      break;
    }
    case 3:
      if (!solid.empty()) {
        tokens.erase(tokens.begin() + static_cast<std::ptrdiff_t>(rng.pick(solid)));
      }
      break;
    case 4:
      if (!solid.empty()) {
        // Parenthesize a run of tokens, or negate it: deeper nesting, other precedence.
        std::size_t a = rng.pick(solid);
        std::size_t b = std::min(tokens.size() - 1, a + rng.below(6));
        const char* open = rng.below(3) == 0 ? "-(" : (rng.below(2) == 0 ? "not (" : "(");
        tokens.insert(tokens.begin() + static_cast<std::ptrdiff_t>(b + 1),
                      {TokenKind::symbol, ")"});
        tokens.insert(tokens.begin() + static_cast<std::ptrdiff_t>(a), {TokenKind::symbol, open});
      }
      break;
    case 5:
      if (!numbers.empty()) {
        // A number becomes an expression over the spec's names.
        Token& t = tokens[rng.pick(numbers)];
        t.text = "(" + t.text + rng.pick(expression_fragments) + ")";
        break;
      }
      [[fallthrough]];
    default:
      if (!solid.empty()) {
        // Duplicate a token: `a b` -> `a a b`, a classic syntax-error maker.
        std::size_t at = rng.pick(solid);
        tokens.insert(tokens.begin() + static_cast<std::ptrdiff_t>(at), tokens[at]);
      }
      break;
  }
  return join(tokens);
}

std::string mutate_declarations(const std::string& text, Rng& rng) {
  std::vector<std::string> declarations = split_declarations(text);
  if (declarations.empty()) {
    return text;
  }
  std::size_t a = rng.below(declarations.size());
  std::size_t b = rng.below(declarations.size());
  switch (rng.below(4)) {
    case 0:  // duplicate: redefinitions, a second reward
      declarations.insert(declarations.begin() + static_cast<std::ptrdiff_t>(b), declarations[a]);
      break;
    case 1:  // drop: a use without its declaration
      declarations.erase(declarations.begin() + static_cast<std::ptrdiff_t>(a));
      break;
    case 2:  // swap: uses before declarations
      std::swap(declarations[a], declarations[b]);
      break;
    default: {  // many copies of one declaration, renamed: large specs
      std::string copy = declarations[a];
      std::size_t count = 1 + rng.below(64);
      for (std::size_t k = 0; k < count; ++k) {
        std::string renamed = copy;
        std::vector<Token> tokens = tokenize(renamed);
        for (std::size_t t = 0; t + 1 < tokens.size(); ++t) {
          // The declared name is the first word after the keyword.
          if (tokens[t].kind == TokenKind::word &&
              (tokens[t].text == "sensor" || tokens[t].text == "const" || tokens[t].text == "let" ||
               tokens[t].text == "action")) {
            for (std::size_t u = t + 1; u < tokens.size(); ++u) {
              if (tokens[u].kind == TokenKind::word) {
                tokens[u].text += "_" + std::to_string(k);
                break;
              }
            }
            break;
          }
        }
        declarations.insert(declarations.begin() + static_cast<std::ptrdiff_t>(a + 1),
                            join(tokens));
      }
      break;
    }
  }
  return join_declarations(declarations);
}

}  // namespace

std::string mutate_spec(const std::string& text, std::size_t max_size, std::uint32_t seed,
                        ByteMutate byte_mutate) {
  Rng rng(seed);
  std::string result;
  std::size_t choice = text.empty() ? 0 : rng.below(16);
  if (choice == 0) {
    // A fresh valid spec from the tests' generator, seeded from the input and the seed.
    std::uint64_t hash = 1469598103934665603ULL;
    for (char c : text) {
      hash = (hash ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
    }
    result = testing::generate_spec(hash ^ rng.next(), "fuzz");
  } else if (choice <= 7) {
    result = mutate_tokens(text, rng);
  } else if (choice <= 11) {
    result = mutate_declarations(text, rng);
  } else {
    // Byte-level edits, but of a copy with room to grow.
    std::vector<std::uint8_t> bytes(text.begin(), text.end());
    bytes.resize(std::max<std::size_t>(max_size, text.size()));
    std::size_t size = byte_mutate(bytes.data(), text.size(), bytes.size());
    result.assign(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(size));
  }
  if (result.size() > max_size) {
    result.resize(max_size);
  }
  return result;
}

std::string cross_over_specs(const std::string& first, const std::string& second,
                             std::size_t max_size, std::uint32_t seed) {
  Rng rng(seed);
  std::vector<std::string> a = split_declarations(first);
  std::vector<std::string> b = split_declarations(second);
  std::vector<std::string> out(a.begin(),
                               a.begin() + static_cast<std::ptrdiff_t>(rng.below(a.size() + 1)));
  for (const std::string& d : b) {
    if (rng.below(2) == 0) {
      out.push_back(d);
    }
  }
  std::string result = join_declarations(out);
  if (result.size() > max_size) {
    result.resize(max_size);
  }
  return result;
}

}  // namespace rewardc::fuzz
