// SPDX-License-Identifier: GPL-3.0-or-later
// graft: a headless, deterministic software renderer for triangle meshes.
//
// Draws one or more triangle meshes, flat shaded, into an RGB image (and from there into a
// PNG file) without OpenGL or any window system: an orthographic camera, a z-buffer, and
// supersampling for anti-aliasing. Meant for previews, documentation pictures and regression
// tests, so the same input always gives a byte-identical image.
//
// This header only declares; the definitions are in <graft/render/render_impl.h>, which the
// compiled graft library includes (in one translation unit).
#pragma once

#include <graft/core/color.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace graft::render {

/// An 8-bit sRGB colour (the library-wide graft::Rgb).
using Rgb = graft::Rgb;

/// One mesh to draw, as plain arrays.
///
/// `triangles` index into `points`. `face_colors` is either empty (every face gets `color`) or
/// holds exactly one colour per triangle. Triangles may be oriented either way: faces are lit
/// from both sides, back faces (whose winding is clockwise as seen from the camera) a little
/// darker so that holes and flipped faces show.
struct RenderMesh {
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<Rgb> face_colors;
  Rgb color{200, 200, 205};
};

/// The direction the model is seen from. The camera is orthographic, so only its direction
/// matters; world axes map to the screen (right, up) as follows:
///  - front: camera on +Z looking along -Z; screen right = +X, screen up = +Y.
///  - side:  camera on +X looking along -X; screen right = -Z, screen up = +Y.
///  - top:   camera on +Y looking along -Y; screen right = +X, screen up = -Z
///           (the front, +Z, of the model is at the bottom of the picture).
///  - iso:   camera on (1,1,1)/sqrt(3) looking at the origin; screen up is +Y projected onto the
///           image plane, (-1,2,-1)/sqrt(6); screen right = (1,0,-1)/sqrt(2).
/// All four are right-handed: right x up = towards the camera.
enum class View { front, side, top, iso };

/// Parses a view name: "front", "side", "top" or "iso" (exact, lower case).
/// Failure: any other string throws graft::Error (invalid_argument) listing the valid names.
/// Complexity: O(length of the name).
View parse_view(const std::string& name);

/// The name parse_view accepts for `view` ("front", "side", "top", "iso").
const char* to_string(View view) noexcept;

/// The fraction of the image width left free on each side of the model: the longer side of the
/// model's projected bounding rectangle covers (1 - 2 * frame_margin) of the image.
inline constexpr double frame_margin = 0.05;

/// How to draw.
///  - view: the camera direction (see View).
///  - size: the image is size x size pixels; valid range [16, 8192].
///  - background: colour of pixels not covered by any triangle.
///  - supersample: each pixel is the box-filtered average of supersample x supersample samples;
///    valid range [1, 4]. 1 gives aliased (hard) edges.
///  - edges: also draw every triangle edge as a thin dark line (about one pixel wide), a
///    wireframe over the shaded surface; hidden edges stay hidden.
struct RenderOptions {
  View view = View::iso;
  int size = 800;
  Rgb background{255, 255, 255};
  int supersample = 2;
  bool edges = false;
};

/// An RGB image: `rgb` holds width * height * 3 bytes, row-major, top row first, R G B per pixel.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};

/// Where render() puts the camera for `meshes` and `options` (see render()): the screen axes,
/// the centre of the framed rectangle (and of the depth range) in those axes, pixels per model
/// unit, and the image size. From it a pixel gives back the ray through it (pixel_ray()), so a
/// stroke drawn on a picture can be put on the surface it shows. Same preconditions and errors
/// as render() (but for supersample). O(points).
struct ViewFrame {
  std::array<double, 3> right{}, up{}, toward{};  ///< toward: from the model to the camera
  std::array<double, 3> centre{};                 ///< along right, up, toward
  double pixels_per_unit = 1, depth = 0;          ///< depth: the depth range's extent
  double extent = 0;                              ///< the framed rectangle's longer side (model units)
  int size = 0;
};
ViewFrame view_frame(const std::vector<RenderMesh>& meshes, const RenderOptions& options);

/// The ray through the centre of pixel (x, y) (pixels, origin at the image's top left corner,
/// fractions allowed) of an image framed by `frame`: `origin` in front of everything framed,
/// `direction` (unit) looking into the picture. O(1).
void pixel_ray(const ViewFrame& frame, double x, double y, std::array<double, 3>& origin,
               std::array<double, 3>& direction);

/// Draws all `meshes` into one image, with one camera framing them all.
///
/// Camera: orthographic along `options.view`, centred on the projected bounding rectangle of
/// every vertex used by a triangle (of all meshes together), scaled so that its longer side
/// covers (1 - 2 * frame_margin) of the image; so the whole model is visible in every view and
/// the scale is the same horizontally and vertically.
/// Shading: one flat normal per face; Lambert lighting from a key light near the camera (a
/// little above and to the left of it) plus ambient, intensity = 0.25 + 0.75 * |n . l|, applied
/// to both sides of a face; back faces get 0.75 of that. The face colour is multiplied by it.
/// Visibility: z-buffer at (size * supersample)^2 samples, each sample covered by a triangle
/// when its centre is inside it; samples on an edge shared by two triangles belong to exactly
/// one of them (top-left rule), so closed surfaces have no cracks and no double coverage.
/// Where two faces are at exactly the same depth, the one drawn first (earlier mesh, then
/// earlier triangle) wins.
///
/// Preconditions (each checked, graft::Error (invalid_argument) when broken):
///  - options.size in [16, 8192] and options.supersample in [1, 4];
///  - at least one triangle in all meshes together ("nothing to draw" otherwise);
///  - every point finite (no NaN or infinity), also points no triangle uses, and the used
///    points not so far apart (beyond ~1e307) that their projected extent overflows;
///  - every triangle index < points.size() of its mesh;
///  - face_colors empty or of size triangles.size().
/// Triangles of zero area (repeated or collinear corners) are skipped, not an error; when all
/// triangles are degenerate the image is just the background.
/// Guarantees: the result is size x size; the same input gives a byte-identical image.
/// Memory: the samples are drawn in horizontal bands of at most 2^24 samples (8 bytes each),
/// plus the result (3 * size^2 bytes), 13 bytes per point and 4 bytes per triangle.
/// Complexity: O(P + T * B + S) for P points, T triangles, B bands (1 for size * supersample
/// <= 4096) and S = (size * supersample)^2 samples; single-threaded.
Image render(const std::vector<RenderMesh>& meshes, const RenderOptions& options);

/// Writes `image` as an 8-bit RGB PNG file at `path`, atomically (see
/// graft::io::write_file_atomically): a reader never sees half a file, and a file already at
/// `path` stays as it was when writing fails.
/// `inputs` are the files the picture was made from; writing over one of them is refused.
/// Failure: graft::Error (invalid_argument) when the image is empty or rgb.size() is not
/// width * height * 3; graft::Error (io) when `path` is one of `inputs`, its folder does not
/// exist or is not writable, or the disk is full.
/// Complexity: O(width * height) (PNG compression).
void write_png(const Image& image, const std::filesystem::path& path,
               const std::vector<std::filesystem::path>& inputs = {});

/// render() then write_png(); the same preconditions and failures as both.
void render_png(const std::vector<RenderMesh>& meshes, const RenderOptions& options, const std::filesystem::path& path,
                const std::vector<std::filesystem::path>& inputs = {});

}  // namespace graft::render
