// Result<T, E>: a value or an error, for a core that has no exceptions.
// Both alternatives are trivially destructible or small PODs in practice; the type is
// constexpr-friendly and allocation-free. [[nodiscard]] so that errors are never dropped.
//
// The core's one error convention:
// - a function that computes a value returns Result<T, E>; one that only succeeds or fails
//   returns Result<void, E> (`return {};` on success, `return fail(e);` on failure);
// - E is an error code enum, or a struct of a `code` enum plus the context (field, offset...);
// - every error code enum has `const char* to_string(Code)` (a short fixed phrase); every error
//   struct with context has `std::size_t describe(const Error&, char* out, std::size_t cap)`,
//   which writes one NUL-terminated line (truncated at cap) and returns its length.
#pragma once

#include <new>
#include <type_traits>
#include <utility>

namespace lazo {

template <class E>
struct Unexpected {
  E error;
};
// Errors go by reference from fail() into the Result: an error struct with context is copied
// once, not once per by-value layer (at -Os GCC does not elide those copies).
template <class E>
constexpr Unexpected<E> fail(const E& e) {
  return Unexpected<E>{e};
}

template <class T, class E>
class [[nodiscard]] Result {
 public:
  static_assert(std::is_trivially_destructible_v<T> && std::is_trivially_destructible_v<E>,
                "core Result holds trivially destructible types only");
  constexpr Result(const T& v) : ok_(true), value_(v) {}  // NOLINT: implicit by design
  constexpr Result(const Unexpected<E>& e) : ok_(false), error_(e.error) {}  // NOLINT

  [[nodiscard]] constexpr bool has_value() const { return ok_; }
  constexpr explicit operator bool() const { return ok_; }
  constexpr const T& operator*() const { return value_; }
  constexpr T& operator*() { return value_; }
  constexpr const T* operator->() const { return &value_; }
  constexpr T* operator->() { return &value_; }
  constexpr const T& value() const { return value_; }
  constexpr const E& error() const { return error_; }

 private:
  bool ok_;
  union {
    T value_;
    E error_;
  };
};

// Success or an error, nothing else: what a check or a step that produces no value returns.
template <class E>
class [[nodiscard]] Result<void, E> {
 public:
  static_assert(std::is_trivially_destructible_v<E>,
                "core Result holds trivially destructible types only");
  // Success: `return {};`. A small error code is zeroed too, so that the two bytes are built
  // in a register (GCC spills a half-set small struct to the stack to return it); a larger
  // error struct is left unset.
  constexpr Result() requires(sizeof(E) <= sizeof(int)) : ok_(true), error_{} {}
  constexpr Result() requires(sizeof(E) > sizeof(int)) : ok_(true) {}
  constexpr Result(const Unexpected<E>& e) : ok_(false), error_(e.error) {}  // NOLINT: implicit

  [[nodiscard]] constexpr bool has_value() const { return ok_; }
  constexpr explicit operator bool() const { return ok_; }
  constexpr const E& error() const { return error_; }

 private:
  bool ok_;
  union {  // unset on success (a small code: zero), as Result<T, E> leaves the unused alternative
    E error_;
  };
};

}  // namespace lazo
