// Result<T, E>: a value or an error, for a core that has no exceptions.
// Both alternatives are trivially destructible or small PODs in practice; the type is
// constexpr-friendly and allocation-free. [[nodiscard]] so that errors are never dropped.
#pragma once

#include <new>
#include <type_traits>
#include <utility>

namespace lazo {

template <class E>
struct Unexpected {
  E error;
};
template <class E>
constexpr Unexpected<E> fail(E e) { return Unexpected<E>{e}; }

template <class T, class E>
class [[nodiscard]] Result {
 public:
  static_assert(std::is_trivially_destructible_v<T> && std::is_trivially_destructible_v<E>,
                "core Result holds trivially destructible types only");
  constexpr Result(const T& v) : ok_(true), value_(v) {}          // NOLINT: implicit by design
  constexpr Result(Unexpected<E> e) : ok_(false), error_(e.error) {}  // NOLINT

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

}  // namespace lazo
