#include "fuzz/geometry_math.hpp"

#include <cmath>
#include <numbers>

namespace asb::fuzz {

using model::Matrix3x4;
using model::Vec3;

namespace {

using Matrix3 = std::array<std::array<double, 3>, 3>;

Matrix3 multiply(const Matrix3& a, const Matrix3& b) {
    Matrix3 r{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) r[i][j] += a[i][k] * b[k][j];
    return r;
}

Matrix3 rotation(int axis, double degrees) {
    const double a = degrees * std::numbers::pi / 180, c = std::cos(a), s = std::sin(a);
    if (axis == 0) return {{{1, 0, 0}, {0, c, -s}, {0, s, c}}};
    if (axis == 1) return {{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}};
    return {{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
}

}  // namespace

Matrix3x4 compose_transform(const Vec3& translate, const Vec3& degrees, const Vec3& scale) {
    const Matrix3 s{{{scale[0], 0, 0}, {0, scale[1], 0}, {0, 0, scale[2]}}};
    const Matrix3 m =
        multiply(rotation(2, degrees[2]), multiply(rotation(1, degrees[1]), multiply(rotation(0, degrees[0]), s)));
    Matrix3x4 out{};
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) out[i * 4 + j] = static_cast<float>(std::abs(m[i][j]) < 1e-12 ? 0.0 : m[i][j]);
        out[i * 4 + 3] = translate[i];
    }
    return out;
}

Vec3 transform_point(const Matrix3x4& m, const Vec3& p) {
    Vec3 out{};
    for (int i = 0; i < 3; ++i)
        out[i] = static_cast<float>(double(m[i * 4]) * p[0] + double(m[i * 4 + 1]) * p[1] + double(m[i * 4 + 2]) * p[2] +
                                    m[i * 4 + 3]);
    return out;
}

Vec3 random_direction(double u, double v) {
    const double z = 2 * u - 1, r = std::sqrt(std::max(0.0, 1 - z * z)), phi = 2 * std::numbers::pi * v;
    return {static_cast<float>(r * std::cos(phi)), static_cast<float>(r * std::sin(phi)), static_cast<float>(z)};
}

size_t primitives_in_data(const model::Geometry& g) {
    if (const auto* t = std::get_if<model::TriangleGeometry>(&g.data)) {
        const auto* data = std::get_if<model::InlineTriangles>(&t->source);
        if (!data) return 0;
        return (t->index_type == model::IndexType::none ? data->positions.size() : data->indices.size()) / 3;
    }
    const auto& a = std::get<model::AabbGeometry>(g.data);
    const auto* boxes = std::get_if<std::vector<model::Aabb>>(&a.source);
    return boxes ? boxes->size() : 0;
}

size_t primitives_built(const model::Geometry& g) {
    const size_t available = primitives_in_data(g);
    return g.range.primitive_count ? std::min<size_t>(*g.range.primitive_count, available) : available;
}

std::vector<std::vector<Vec3>> built_primitives(const model::Geometry& g) {
    std::vector<std::vector<Vec3>> out;
    const size_t count = primitives_built(g);
    if (const auto* t = std::get_if<model::TriangleGeometry>(&g.data)) {
        const auto* data = std::get_if<model::InlineTriangles>(&t->source);
        if (!data) return out;
        const bool indexed = t->index_type != model::IndexType::none;
        for (size_t p = 0; p < count; ++p) {
            std::vector<Vec3> corners;
            for (size_t k = 0; k < 3; ++k) {
                Vec3 v = data->positions[indexed ? data->indices[3 * p + k] : 3 * p + k];
                if (t->transform) v = transform_point(*t->transform, v);
                corners.push_back(v);
            }
            bool inactive = false;
            for (const auto& v : corners) inactive = inactive || std::isnan(v[0]);
            out.push_back(inactive ? std::vector<Vec3>{} : corners);
        }
        return out;
    }
    const auto& a = std::get<model::AabbGeometry>(g.data);
    const auto* boxes = std::get_if<std::vector<model::Aabb>>(&a.source);
    if (!boxes) return out;
    for (size_t p = 0; p < count; ++p) {
        const auto& m = (*boxes)[p].min_max;
        if (std::isnan(m[0])) {
            out.emplace_back();
            continue;
        }
        out.push_back({Vec3{m[0], m[1], m[2]}, Vec3{m[3], m[4], m[5]},
                       Vec3{0.5f * (m[0] + m[3]), 0.5f * (m[1] + m[4]), 0.5f * (m[2] + m[5])}});
    }
    return out;
}

}  // namespace asb::fuzz
