// Internal: a 5 x 7 bitmap font (digits, capitals, a few signs) for the colour bar.
#pragma once
#include <pointjet/render.hpp>

#include <string>

namespace pointjet::detail {

constexpr int kGlyphWidth = 5, kGlyphHeight = 7, kGlyphAdvance = 6;  // in font pixels

// Width in pixels of `text` drawn at `scale` (each font pixel a scale x scale block).
int text_width(const std::string& text, int scale);

// Draws `text` with its top-left corner at (x, y); lower case is drawn as upper case and
// a character the font lacks as a blank. Pixels outside the image are skipped.
void draw_text(Image& image, int x, int y, const std::string& text, int scale, Rgb colour);

}  // namespace pointjet::detail
