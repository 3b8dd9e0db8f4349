"""Reading a real manual's own print: counts, article numbers, step numbers, callouts, inventory.

    ocr         the PP-OCRv4 recogniser (from the rapidocr-onnxruntime wheel, on onnxruntime), digits and x
    glyphs      where short printed strings are: glyph-sized ink linked into lines, at any angle
    words       lines read into counts ("4x"), articles ("100001") and bold numbers; text-layer words merged
    containers  zoom circles (Hough) and frames (rectangular outlines)
    steps       the printed step numbers in sequence, and each step's region on its page
    pages       each page's kind: cover, info, inventory, steps, end
    inventory   each inventory item: drawing, count, article; tool or fastener
    callouts    each step's "Nx" with the article(s) of what it labels
    reader      the whole manual: :func:`read_manual`
    propose     a catalog proposed from what was read (hardware, tools, body parts)

Everything here takes pixel arrays and returns frozen values (:mod:`.model`); files are read and written
by ``ingest/``, ``io/`` and ``cli/``.
"""
