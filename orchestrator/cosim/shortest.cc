// Python's repr of a double, fast, for the compiled loop's CSV (loop.c, when double-conversion is there).
//
// repr gives the shortest digits that read back to the same double (David Gay's dtoa, mode 0), then lays them out by
// pystrtod.c's format_float_short for 'r': exponent notation when the decimal point is at <= -4 or > 16 (two digits
// of exponent at least, with its sign), else positional with ".0" after an integer. Google's double-conversion
// (Debian's libdouble-conversion-dev) gives the same shortest digits (the shortest string that reads back, the
// nearest of those) some ten times faster; this lays them out the same way. tests/test_compiled_loop.py checks it
// against repr on a million doubles of every exponent.
#include <cmath>
#include <cstdlib>

#include <double-conversion/double-to-string.h>

extern "C" int wec_repr(double value, char *out) {
    int n = 0;
    if (std::isnan(value)) {
        out[n++] = 'n', out[n++] = 'a', out[n++] = 'n';
        out[n] = '\0';
        return n;
    }
    if (std::isinf(value)) {
        if (value < 0) out[n++] = '-';
        out[n++] = 'i', out[n++] = 'n', out[n++] = 'f';
        out[n] = '\0';
        return n;
    }
    char digits[32];
    bool negative;
    int length, point;
    double_conversion::DoubleToStringConverter::DoubleToAscii(
        value, double_conversion::DoubleToStringConverter::SHORTEST, 0, digits, sizeof digits, &negative, &length,
        &point);
    if (negative) out[n++] = '-';
    if (point <= -4 || point > 16) {  // d.ddde+XX
        out[n++] = digits[0];
        if (length > 1) {
            out[n++] = '.';
            for (int i = 1; i < length; i++) out[n++] = digits[i];
        }
        int exponent = point - 1;
        out[n++] = 'e';
        out[n++] = exponent < 0 ? '-' : '+';
        exponent = std::abs(exponent);
        char reversed[8];
        int k = 0;
        do {
            reversed[k++] = static_cast<char>('0' + exponent % 10);
            exponent /= 10;
        } while (exponent);
        if (k < 2) reversed[k++] = '0';
        while (k) out[n++] = reversed[--k];
    } else if (point <= 0) {  // 0.000ddd
        out[n++] = '0', out[n++] = '.';
        for (int i = 0; i < -point; i++) out[n++] = '0';
        for (int i = 0; i < length; i++) out[n++] = digits[i];
    } else if (point >= length) {  // ddd000.0
        for (int i = 0; i < length; i++) out[n++] = digits[i];
        for (int i = length; i < point; i++) out[n++] = '0';
        out[n++] = '.', out[n++] = '0';
    } else {  // ddd.ddd
        for (int i = 0; i < length; i++) {
            if (i == point) out[n++] = '.';
            out[n++] = digits[i];
        }
    }
    out[n] = '\0';
    return n;
}
