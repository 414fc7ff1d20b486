#pragma once

namespace kpam2 {
// "0.1.0" — the project version from CMakeLists.txt.
const char* Version();
// Short git revision of the source tree at configure time, "-dirty" when it had changes.
const char* GitRevision();
}  // namespace kpam2
