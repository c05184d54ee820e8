// Field splitting and number parsing for the line-based text formats
// (ground truth, detections, homographies), with file:line messages.
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace aerostack {

std::string Trim(std::string_view s);
// Comma-separated if the line has a comma, else whitespace-separated.
// Trailing empty fields are dropped.
std::vector<std::string> SplitFields(std::string_view line);
// Parses a finite number or throws aerostack::Error("<where>: <what> "x" is
// not a number").
double ParseNumber(const std::string& field, const std::string& where, const char* what);
// Parses an integral number that fits in an int (frame numbers, ids, class
// numbers; "3.0" is accepted) or throws aerostack::Error naming `where`.
int ParseInteger(const std::string& field, const std::string& where, const char* what);

// Calls fn(fields, "name:line") for every line that is neither blank nor a
// '#' comment.
void ForEachDataLine(std::string_view text, const std::string& name,
                     const std::function<void(const std::vector<std::string>&,
                                              const std::string&)>& fn);
// Parses "WIDTHxHEIGHT" (or "WIDTHXHEIGHT"), both positive integers and
// nothing else; false (outputs unchanged) otherwise.
bool ParseFrameSize(std::string_view text, int* width, int* height);
// Reads a whole text file; throws aerostack::Error naming `what` and path.
std::string ReadTextFile(const std::string& path, const char* what);

}  // namespace aerostack
