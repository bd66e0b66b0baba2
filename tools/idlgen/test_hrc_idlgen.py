#!/usr/bin/env python3
"""Error messages of hrc_idlgen (unittest; run directly or via CTest test_idlgen_errors)."""
import os
import subprocess
import sys
import tempfile
import textwrap
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import hrc_idlgen  # noqa: E402


class IdlgenErrors(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)

    def write(self, name, text):
        path = os.path.join(self.tmp.name, name)
        with open(path, "w", encoding="utf-8") as f:
            f.write(textwrap.dedent(text))
        return path

    def read_out(self, name):
        with open(os.path.join(self.tmp.name, "out", "hrc_idl", name), encoding="utf-8") as f:
            return f.read()

    def error(self, text, name="t.idl"):
        path = self.write(name, text)
        with self.assertRaises(hrc_idlgen.IdlError) as cm:
            hrc_idlgen.generate([path], [], os.path.join(self.tmp.name, "out"), True)
        return str(cm.exception)

    def ok(self, text, name="t.idl"):
        path = self.write(name, text)
        return hrc_idlgen.generate([path], [], os.path.join(self.tmp.name, "out"), True)

    def test_missing_final(self):
        msg = self.error("""\
            module m {
              struct S { long a; };
            };
            """)
        self.assertIn("t.idl:2:", msg)
        self.assertIn("struct 'm::S' must be annotated @final", msg)

    def test_appendable_and_mutable_rejected(self):
        for ext in ("appendable", "mutable"):
            msg = self.error(f"module m {{ @{ext} struct S {{ long a; }}; }};")
            self.assertIn(f"struct 'm::S' is @{ext}; only @final is allowed", msg)

    def test_string_key(self):
        msg = self.error("""\
            module m {
              @final struct S {
                @key string name;
                long v;
              };
            };
            """)
        self.assertIn("t.idl:3:", msg)
        self.assertIn("key member 'm::S::name' has type string", msg)
        self.assertIn("fixed-size", msg)

    def test_sequence_key(self):
        msg = self.error("module m { @final struct S { @key sequence<octet, 4> id; }; };")
        self.assertIn("key member 'm::S::id' has type sequence<octet, 4>", msg)

    def test_key_larger_than_16_bytes(self):
        msg = self.error("""\
            module m {
              @final struct S {
                @key long a;
                @key long long b;
                @key octet c;
                double v;
              };
            };
            """)
        self.assertIn("key of struct 'm::S' is 17 bytes", msg)
        self.assertIn("at most 16 bytes", msg)

    def test_key_of_exactly_16_bytes_with_padding_is_fine(self):
        files = self.ok("module m { @final struct S { @key long a; @key long long b; }; };")
        self.assertEqual(files[0].items[0].keyed, True)
        hpp = self.read_out("t.hpp")
        self.assertIn("max_key_size = 16;", hpp)

    def test_unknown_type(self):
        msg = self.error("""\
            module m {
              @final struct S {
                Foo f;
              };
            };
            """)
        self.assertIn("t.idl:3:", msg)
        self.assertIn("unknown type 'Foo'", msg)

    def test_syntax_error_with_line_number(self):
        msg = self.error("""\
            module m {
              @final struct S {
                long a
                long b;
              };
            };
            """)
        self.assertIn("t.idl:4:", msg)
        self.assertIn("expected ';' after member 'a' of 'm::S', got 'long'", msg)

    def test_unterminated_module(self):
        msg = self.error("module m { @final struct S { long a; };\n")
        self.assertIn("expected '}' to close module 'm'", msg)

    def test_named_constant_in_string_bound(self):
        msg = self.error("module m { const long N = 4; @final struct S { string<N> s; }; };")
        self.assertIn("a string bound must be an integer literal", msg)

    def test_enumerator_clash(self):
        msg = self.error("module m { enum A { X, Y }; enum B { Y, Z }; };")
        self.assertIn("enumerator 'Y' of enum 'm::B' clashes", msg)

    def test_cpp_keyword_member(self):
        msg = self.error("module m { @final struct S { long class; }; };")
        self.assertIn("'class' is a C++ keyword", msg)

    def test_unsupported_union(self):
        msg = self.error("module m { union U switch (long) { case 1: long a; }; };")
        self.assertIn("'union' is not supported", msg)

    def test_missing_include(self):
        msg = self.error('#include "nope.idl"\nmodule m { @final struct S { long a; }; };')
        self.assertIn("t.idl:1:", msg)
        self.assertIn("cannot find included file 'nope.idl'", msg)

    def test_include_and_relative_names(self):
        self.write("base.idl", "module b { module msg { @final struct P { double x; }; enum E { E_A, E_B }; }; };")
        files = self.ok("""\
            #include "base.idl"
            module b { module msg {
              // @hrc:topic
              @final struct Q { P p; E e; ::b::msg::P q[2][3]; sequence<sequence<E, 2> > s; };
            }; };
            """)
        q = files[0].items[0]
        self.assertTrue(q.topic)
        all_types = self.read_out("all_types.hpp")
        self.assertIn("#define HRC_IDL_FOR_EACH_TOPIC_TYPE(X) X(::b::msg::Q)", all_types)
        self.assertIn('#include "hrc_idl/t.hpp"', all_types)

    def test_topic_marker_must_precede_struct(self):
        msg = self.error("module m {\n// @hrc:topic\nenum E { A };\n};")
        self.assertIn("t.idl:3:", msg)
        self.assertIn("must directly precede a struct", msg)

    def test_json_conversions_emitted(self):
        self.ok("""\
            module b { module msg {
              enum E { A, B };
              @final struct P { long x; };
              @final struct Q { P p; E e; P q[2][3]; sequence<string<4>, 2> s; };
            }; };
            """)
        hdr = self.read_out("t_json.hpp")
        self.assertIn("nlohmann::json to_json_value(const Q& v);", hdr)
        self.assertIn("from_json_value(const nlohmann::json& j, E& v, const std::string& path = {});", hdr)
        src = self.read_out("t_json.cpp")
        self.assertIn('if (s == "B") { v = E::B; return std::nullopt; }', src)
        self.assertIn("seq_from_json(val, v.s, p, 2,", src)
        self.assertIn("string_from_json(j0, x0, p0, 4)", src)
        self.assertIn('unknown_field(path, key, "b::msg::Q", "p, e, q, s")', src)
        self.assertIn('#include "hrc_idl/t_json.hpp"', self.read_out("all_json.hpp"))
        self.assertIn("namespace hrc::idl::json_detail", self.read_out("json_base.hpp"))

    def test_cli_reports_error_and_exit_code(self):
        path = self.write("bad.idl", "module m { struct S { long a; }; };")
        r = subprocess.run([sys.executable, os.path.join(HERE, "hrc_idlgen.py"), "--check", path],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 1)
        self.assertIn("bad.idl:1:", r.stderr)
        self.assertIn("must be annotated @final", r.stderr)


if __name__ == "__main__":
    unittest.main()
