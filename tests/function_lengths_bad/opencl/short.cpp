// Constructs the brace counting must get right: a constructor's initializer list with brace
// initializers and a lambda, a table, a class with inline methods, braces in strings.
#include <functional>
#include <string>

namespace demo {

const char* const kTable[] = {"{", "}", "{{"};

struct Holder {
  Holder();
  int get() const { return value_; }
  int value_{0};
  std::function<int()> f_;
  std::string s_;
};

Holder::Holder() : value_{1}, f_([] { return 2; }), s_{"}"} {
  value_ += f_();
}

}  // namespace demo
