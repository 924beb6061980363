#!/usr/bin/env python3
"""tools/check_layers.py on a small tree of its own: every include form that
points where its room's targets do not link is refused, every one that
points where they do passes, and the document check sees a wrong row.

  tools/check_layers_test.py
"""
import pathlib
import sys
import tempfile
import unittest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import check_layers  # noqa: E402

RULES = {
    "core/ariso/base": {"folder": "core/ariso/base", "targets": ["b"], "may_include": []},
    "core/ariso/top": {"folder": "core/ariso/top", "targets": ["t"], "may_include": ["core/ariso/base"]},
    "server": {"folder": "server", "targets": ["s"], "may_include": ["core/ariso/top"]},
}


class CheckLayers(unittest.TestCase):
    def tree(self, files):
        root = pathlib.Path(self.enterContext(tempfile.TemporaryDirectory())).resolve()
        for path, text in {"core/ariso/base/grid.h": "", "core/ariso/top/top.h": "", "server/engine.h": "",
                           **files}.items():
            (root / path).parent.mkdir(parents=True, exist_ok=True)
            (root / path).write_text(text, encoding="utf-8")
        return root

    def errors(self, files):
        return check_layers.check(self.tree(files), RULES)

    def test_includes_where_the_targets_link_pass(self):
        self.assertEqual(self.errors({
            "core/ariso/top/a.cc": '#include "ariso/base/grid.h"\n#include "top.h"\n#include <vector>\n',
            "server/a.cc": '#include <ariso/top/top.h>\n#include "engine.h"\n#include "isosurface.pb.h"\n',
        }), [])

    def test_every_form_of_a_wrong_include_is_refused(self):
        for name, text in {
            "quoted": '#include "ariso/top/top.h"\n',
            "angled": "#include <ariso/top/top.h>\n",
            "relative": '#include "../top/top.h"\n',
            "spaced": '#  include   "ariso/top/top.h"\n',
            "another room's short name": '#include "engine.h"\n',
        }.items():
            with self.subTest(name):
                errors = self.errors({"core/ariso/base/a.cc": text})
                self.assertEqual(len(errors), 1, errors)
                self.assertIn("core/ariso/base/a.cc:1", errors[0])

    def test_a_room_reaches_only_what_it_links_directly(self):
        errors = self.errors({"server/a.cc": '#include "ariso/base/grid.h"\n'})
        self.assertEqual(len(errors), 1, errors)
        self.assertIn("link only core/ariso/top", errors[0])

    def test_a_folder_of_the_library_that_is_no_room_is_refused(self):
        errors = self.errors({"core/ariso/stray/x.h": ""})
        self.assertEqual(len(errors), 1, errors)
        self.assertIn("core/ariso/stray", errors[0])

    def test_the_document_holds_the_rule(self):
        table = check_layers.table(RULES)
        doc = f"text\n{check_layers.TABLE_BEGIN}\n{table}\n{check_layers.TABLE_END}\n"
        self.assertTrue(check_layers.check_doc(doc, RULES))
        wrong = doc.replace("| `server` | `core/ariso/top` |", "| `server` | `core/ariso/base`, `core/ariso/top` |")
        self.assertNotEqual(wrong, doc)
        self.assertFalse(check_layers.check_doc(wrong, RULES))
        self.assertFalse(check_layers.check_doc("no table", RULES))


if __name__ == "__main__":
    unittest.main()
