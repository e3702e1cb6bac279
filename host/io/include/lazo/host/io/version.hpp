#pragma once
namespace lazo::host {
// "lazo 0.1.0" — the version of the host tools and the protocols they speak.
const char* version_string();
}  // namespace lazo::host
