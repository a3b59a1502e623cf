#include "io/yaml_read.h"

#include <cstdio>
#include <exception>
#include <stdexcept>

#include <opencv2/core.hpp>

#include "cli/command.h"
#include "io/limits.h"

namespace zc::io {

namespace {

std::string hex(char c)
{
    char b[8];
    std::snprintf(b, sizeof b, "0x%02X", unsigned(static_cast<unsigned char>(c)));
    return b;
}

} // namespace

void check_yaml_mapping(const std::string &text, const std::string &path)
{
    if (text.find('\0') != std::string::npos)
        throw InputError(path + ": a NUL byte: not a YAML text file");
    bool content = false, directive = false, marker = false;
    int lineno = 0;
    for (size_t at = 0; at < text.size();) {
        size_t end = text.find('\n', at);
        if (end == std::string::npos)
            end = text.size();
        const std::string line = text.substr(at, end - at);
        at = end + 1;
        lineno++;
        const size_t first = line.find_first_not_of(" \t\r");
        if (first == std::string::npos || line[first] == '#')
            continue;
        const auto where = [&]() { return path + ":" + std::to_string(lineno) + ": "; };
        if (first > 0 && !content)
            throw InputError(where() + "the first entry is indented: expected a key at column 0 (a mapping, as "
                                       "OpenCV and ROS write)");
        if (first > 0)
            continue;
        const char c = line[0];
        if (!content && c == '%' && line.compare(0, 5, "%YAML") == 0 && !directive && !marker) {
            directive = true;
            continue;
        }
        if (!content && line.compare(0, 3, "---") == 0 && line.find_first_not_of(" \t\r", 3) == std::string::npos &&
            !marker) {
            marker = true;
            continue;
        }
        if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'))
            throw InputError(where() + (c > ' ' && c < 127 ? "'" + std::string(1, c) + "'" : "a byte " + hex(c)) +
                             " at column 0: expected a key (one YAML mapping, as OpenCV and ROS write; no "
                             "sequence, flow collection or second document at the top level)");
        content = true;
    }
    if (!content)
        throw InputError(path + ": no key: an empty YAML document");
}

cv::FileStorage open_yaml_text(std::string text, const std::string &path, bool allow_xml)
{
    const size_t start = text.find_first_not_of(" \t\r\n");
    if (start == std::string::npos)
        throw InputError(path + ": empty file");
    const bool xml = allow_xml && text[start] == '<';
    if (xml) {
        if (text.find('\0') != std::string::npos)
            throw InputError(path + ": a NUL byte: not an XML text file");
    } else {
        check_yaml_mapping(text, path);
        // ROS writes plain YAML without OpenCV's "%YAML" directive, which FileStorage needs.
        if (text.compare(start, 5, "%YAML") != 0)
            text = "%YAML:1.0\n" + text;
    }
    cv::FileStorage fs;
    try {
        if (!fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY |
                               (xml ? cv::FileStorage::FORMAT_XML : cv::FileStorage::FORMAT_YAML)))
            throw InputError(path + ": not a readable YAML file");
    } catch (const cv::Exception &e) {
        throw InputError(path + ": not a readable YAML file (" + e.msg + ")");
    } catch (const InputError &) {
        throw;
    } catch (const std::length_error &) {
        throw InputError(path + ": not a readable YAML file (a key or string longer than OpenCV's reader takes)");
    } catch (const std::exception &e) {
        throw InputError(path + ": not a readable YAML file (" + e.what() + ")");
    }
    return fs;
}

cv::FileStorage open_yaml_file(const std::string &path)
{
    return open_yaml_text(read_file_bounded(path, true), path);
}

cv::Mat read_opencv_matrix(const cv::FileNode &node, const std::string &where, size_t max_elements)
{
    if (node.empty() || node.isNone())
        throw InputError(where + ": missing");
    if (!node.isMap())
        throw InputError(where + ": not an OpenCV matrix (rows, cols, dt, data)");
    const cv::FileNode rows = node["rows"], cols = node["cols"], dt = node["dt"], data = node["data"];
    if (!rows.isInt() || !cols.isInt())
        throw InputError(where + ": rows and cols must be integers");
    const long long r = int(rows), c = int(cols);
    if (r < 0 || c < 0 || (r > 0 && c > 0 && size_t(r) * size_t(c) > max_elements))
        throw InputError(where + ": " + std::to_string(r) + " x " + std::to_string(c) + " is not a matrix size (at most " +
                         std::to_string(max_elements) + " elements)");
    std::string type;
    if (dt.isString())
        type = std::string(dt);
    if (type.size() != 1 || std::string("ucwsifd").find(type[0]) == std::string::npos)
        throw InputError(where + ": dt must be one of u c w s i f d (one channel)");
    if (!data.isSeq() || data.size() != size_t(r * c))
        throw InputError(where + ": data must be a list of rows x cols = " + std::to_string(r * c) + " numbers");
    for (const cv::FileNode &x : data)
        if (!x.isInt() && !x.isReal())
            throw InputError(where + ": data holds something that is not a number");
    cv::Mat m;
    try {
        node >> m;
    } catch (const cv::Exception &e) {
        throw InputError(where + ": not a matrix (" + e.msg + ")");
    }
    cv::Mat d;
    m.convertTo(d, CV_64F);
    return d;
}

} // namespace zc::io
