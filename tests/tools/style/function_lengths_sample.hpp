// The sample of ctest style.function_length_scanner: scripts/function-lengths --selftest must
// find exactly the functions named by the "expect:" comments, in this order, with these lengths
// (lines from the name to the closing brace). Not compiled: it is read by the scanner only.
#include <cstdint>

namespace sample {

int free_function(int a) {  // expect: free_function 4
  const char* s = "a { brace in a string";
  return a + (s[0] == '{' ? 1 : 0);
}

template <typename T>
T templated(T a,
            T b) {  // expect: templated 4
  return a + b;
}

class Widget : public Base<int> {
 public:
  Widget(int a, int b) : a_(a), b_{b}, c_(Widget::make(a)) {}  // expect: Widget 1
  Widget(const char* s)  // expect: Widget 4
      : Base<int>(s), a_{1},
        b_(2) {
  }
  ~Widget() { a_ = 0; }  // expect: ~Widget 1
  bool operator==(const Widget& o) const { return a_ == o.a_; }  // expect: operator== 1
  int operator()(int x) const noexcept(true) { return x; }  // expect: operator() 1
  int& operator[](std::size_t k) { return a_; }  // expect: operator[] 1
  auto size() const -> decltype(a_ + 1) { return a_; }  // expect: size 1
  template <typename F>
  void each(F f)
    requires(sizeof(F) > 0)
  {  // expect: each 5
    f(a_);
  }

 private:
  int a_ = 0;
  int b_{0};
  int table_[2][3]{};
  static int make(int a);
};

int Widget::make(int a) {  // expect: Widget::make 12
  auto twice = [](int x) {
    return 2 * x;
  };
  struct Local {
    int f() { return 1; }
  };
  if (a > 1'000) {
    return twice(a);
  }
  return Local{}.f() + R"({{{ raw )";
}

template <typename B>
void Holder<B>::poll() {  // expect: Holder::poll 9
#if defined(ONE)
  if (b_.ready()) {
#else
  if (b_.ready() && other) {
#endif
    b_.go();
  }
}

const auto kSquare = [](int x) {  // expect: lambda 3
  return x * x;
};

TEST(Suite, Name) {  // expect: TEST(Suite,Name) 3
  EXPECT_EQ(free_function(1), 1);
}

}  // namespace sample
