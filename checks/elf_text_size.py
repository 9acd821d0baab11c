#!/usr/bin/env python3
"""Print the text size of an ELF file (as `size` counts it: every allocated,
read-only section, i.e. code plus constants); exit 1 above a budget.

Usage: elf_text_size.py FILE [BUDGET_BYTES]

Reads the section headers directly (32- and 64-bit, either endianness), so no
binutils are needed.
"""
import struct
import sys

SHF_WRITE = 0x1
SHF_ALLOC = 0x2
SHF_EXECINSTR = 0x4


def text_sections(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] != b"\x7fELF":
        raise SystemExit(f"{path}: not an ELF file")
    is64 = data[4] == 2
    end = "<" if data[5] == 1 else ">"
    if is64:
        shoff, = struct.unpack_from(end + "Q", data, 0x28)
        shentsize, shnum, shstrndx = struct.unpack_from(end + "HHH", data, 0x3A)
    else:
        shoff, = struct.unpack_from(end + "I", data, 0x20)
        shentsize, shnum, shstrndx = struct.unpack_from(end + "HHH", data, 0x2E)

    def header(i):
        off = shoff + i * shentsize
        if is64:
            name, typ, flags, _addr, _off, size = struct.unpack_from(end + "IIQQQQ", data, off)
        else:
            name, typ, flags, _addr, _off, size = struct.unpack_from(end + "IIIIII", data, off)
        return name, typ, flags, size, _off

    _, _, _, _, stroff = header(shstrndx)
    out = []
    for i in range(shnum):
        name, typ, flags, size, _ = header(i)
        if flags & SHF_ALLOC and not flags & SHF_WRITE and typ != 8:  # 8 = SHT_NOBITS
            raw = data[stroff + name:data.index(b"\0", stroff + name)]
            out.append((raw.decode(), size, bool(flags & SHF_EXECINSTR)))
    return out


def main():
    path = sys.argv[1]
    budget = int(sys.argv[2]) if len(sys.argv) > 2 else None
    sections = text_sections(path)
    total = sum(size for _, size, _ in sections)
    for name, size, code in sections:
        print(f"{name:<24} {size:>8} B {'code' if code else 'read-only data'}")
    print(f"text (code + rodata)     {total:>8} B ({total / 1024:.1f} KiB)")
    if budget is not None:
        if total > budget:
            print(f"FAIL: text {total} B exceeds the budget of {budget} B")
            return 1
        print(f"ok: within the budget of {budget} B")
    return 0


if __name__ == "__main__":
    sys.exit(main())
