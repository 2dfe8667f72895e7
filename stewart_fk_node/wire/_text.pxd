# cython: language_level=3
"""Declarations of the compiled number formatting (see _text.pyx)."""

from libc.stdint cimport int64_t

cdef int64_t put_text(unsigned char* out, int64_t pos, const unsigned char* text,
                      int64_t length) noexcept nogil
cdef int64_t put_int(unsigned char* out, int64_t pos, int64_t value) noexcept nogil
cdef int64_t put_number(unsigned char* out, int64_t pos, double x, int64_t places,
                        bint fixed) noexcept nogil
cdef int64_t begin_string(unsigned char* out, int64_t pos) noexcept nogil
cdef int64_t end_string(unsigned char* out, int64_t data_at, int64_t pos) noexcept nogil
cdef int64_t put_string(unsigned char* out, int64_t pos, const unsigned char* text,
                        int64_t length) noexcept nogil
