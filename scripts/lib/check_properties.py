#!/usr/bin/env python3
"""Fails when a RapidCheck property's result could be ignored (docs: #25, "tests that can fail").

rc::check returns whether the property held; a bare call only prints a failure and the test
passes. Every call must be one of:
  EXPECT_TRUE(rc::check(...)) or ASSERT_TRUE(rc::check(...));
  const bool NAME = rc::check(...), with EXPECT_TRUE(NAME) or ASSERT_TRUE(NAME) after it;
  return rc::check(...) in a function declared [[nodiscard]].
Usage: check_properties.py FILE...   (scripts/test passes every tracked test source)
"""
import re
import sys

bad = []
for path in sys.argv[1:]:
    text = open(path, encoding="utf-8").read()
    for m in re.finditer(r"rc::check\(", text):
        line = text.count("\n", 0, m.start()) + 1
        before = text[max(0, m.start() - 200):m.start()]
        after = text[m.end():]
        if re.search(r"(EXPECT|ASSERT)_TRUE\(\s*$", before):
            continue
        named = re.search(r"\bbool\s+(\w+)\s*=\s*$", before)
        if named and re.search(r"(EXPECT|ASSERT)_TRUE\(\s*%s\s*\)" % named.group(1), after):
            continue
        if re.search(r"return\s+$", before):
            # The enclosing function: from the end of the previous top-level block.
            function = text[text.rfind("\n}", 0, m.start()) + 1:m.start()]
            if "[[nodiscard]]" in function:
                continue
        bad.append(f"{path}:{line}: the result of rc::check can be ignored")
for b in bad:
    print(b, file=sys.stderr)
sys.exit(1 if bad else 0)
