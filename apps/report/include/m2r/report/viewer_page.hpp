#pragma once
// The 3-D viewer's page (docs/viewer.md): one self-contained HTML file that plays data m2r wrote. The page
// computes no kinematics: every body pose it shows is in the data (viewer_data.hpp); it places each module
// type's static geometry (boxes, face labels, dock markers, sensor cones) at those poses and draws them with
// three.js. three.js and the viewer's own script (apps/viewer/src) are bundled at build time by esbuild
// (apps/viewer/build.mjs, from the npm packages pinned in apps/viewer/package-lock.json) and compiled into
// this library, so writing a page reads no file and the page makes no network request.
#include <string>
#include <string_view>

namespace m2r::report {

/// The bundled viewer script (three.js, its orbit controls and apps/viewer/src): JavaScript text.
std::string_view viewerScript();

/// A complete HTML document: `title` (escaped), the viewer script and `data_json` (a JSON object in the
/// schema of docs/viewer.md "Data", as text) inlined. The data is embedded so that no "</script" sequence in
/// it ends its element.
std::string viewerPageHtml(const std::string& title, const std::string& data_json);

}  // namespace m2r::report
