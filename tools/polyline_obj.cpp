// SPDX-License-Identifier: MPL-2.0
/// @file polyline_obj.cpp
/// @brief OBJ polylines and texture coordinates for the CLI (see polyline_obj.h). Written by
/// hand: the project's OBJ reader (io/read_obj.cpp) keeps faces only, by design.
#include "tools/polyline_obj.h"

#include "io/errors.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace quadcrust::tools {

ObjPolylines readObjPolylines(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, std::string("cannot open: ") + std::strerror(errno));
    ObjPolylines out;
    std::vector<std::array<double, 3>> v;
    std::string line;
    std::size_t lineNo = 0;
    auto fail = [&](const std::string& msg) { throw InputError(path, "line " + std::to_string(lineNo) + ": " + msg); };
    auto numbers = [&](std::istringstream& s, double* x, int n, const char* what) {
        for (int k = 0; k < n; ++k) {
            std::string tok;
            if (!(s >> tok)) fail(std::string(what) + " has fewer than " + std::to_string(n) + " numbers");
            char* end = nullptr;
            x[k] = std::strtod(tok.c_str(), &end);
            if (end == tok.c_str() || *end != '\0' || !std::isfinite(x[k]))
                fail(std::string(what) + ": '" + tok.substr(0, 40) + "' is not a finite number");
        }
    };
    while (std::getline(in, line)) {
        ++lineNo;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        std::istringstream s(line);
        std::string key;
        if (!(s >> key) || key[0] == '#') continue;
        if (key == "v") {
            std::array<double, 3> p{};
            numbers(s, p.data(), 3, "vertex");
            v.push_back(p);
        } else if (key == "vt") {
            double t[2];
            numbers(s, t, 2, "texture coordinate");
            out.texcoords.push_back({t[0], t[1]});
        } else if (key == "f") {
            ++out.faces;
        } else if (key == "l") {
            std::vector<std::array<double, 3>> poly;
            std::string tok;
            while (s >> tok) {
                const std::string idx = tok.substr(0, tok.find('/'));
                char* end = nullptr;
                errno = 0;
                const long long i = std::strtoll(idx.c_str(), &end, 10);
                if (idx.empty() || *end != '\0' || errno != 0 || i == 0)
                    fail("polyline index '" + tok.substr(0, 40) + "' is not a nonzero integer");
                const long long at = i > 0 ? i - 1 : static_cast<long long>(v.size()) + i;
                if (at < 0 || at >= static_cast<long long>(v.size()))
                    fail("polyline index " + std::to_string(i) + " out of range (" + std::to_string(v.size()) +
                         " vertices so far)");
                poly.push_back(v[static_cast<std::size_t>(at)]);
            }
            out.lines.push_back(std::move(poly));
        }
    }
    if (in.bad()) throw InputError(path, "read error after line " + std::to_string(lineNo));
    out.vertices = v.size();
    return out;
}

} // namespace quadcrust::tools
