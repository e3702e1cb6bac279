#include "lazo/host/io/version.hpp"
namespace lazo::host {
const char* version_string() { return "lazo 0.1.0"; }
}  // namespace lazo::host
