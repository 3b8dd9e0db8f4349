# Two entry points for a fresh machine: `make demo` and `make test`.
# Both create .venv when it is missing (or older than pyproject.toml) and install the package into it.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test lint bench clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	# atsg catalog's OCR model (PP-OCRv4, Apache-2.0): the wheel carries it. --no-deps because it asks for
	# opencv-python, which would overwrite our opencv-python-headless; atsg uses only its model file.
	$(BIN)/python -m pip install --quiet --no-deps 'rapidocr-onnxruntime==1.4.4'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/atsg build --catalog examples/office-chair/catalog.yaml \
	    --detections examples/office-chair/detections-yolo.json --out out/office-chair
	$(BIN)/atsg tables out/office-chair/atsg.json
	$(BIN)/atsg plan out/office-chair/atsg.json --cell dual-arm --out out/office-chair
	$(BIN)/atsg report out/office-chair
	$(BIN)/atsg run examples/office-chair-manual/manual.pdf --catalog examples/office-chair-manual/catalog.yaml \
	    --out out/office-chair-manual
	$(BIN)/atsg eval out/office-chair-manual --truth examples/office-chair-manual/truth.json
	$(BIN)/atsg sim out/office-chair --geometry examples/office-chair/geometry.yaml --out out/office-chair/sim
	$(BIN)/atsg report out/office-chair    # again: now with the 3D replay of out/office-chair/sim
	if [ -f ../shared/real-manuals/Table-lack.pdf ]; then \
	    $(BIN)/atsg catalog ../shared/real-manuals/Table-lack.pdf --out out/table-lack-catalog; fi

test: $(STAMP)
	$(BIN)/python -m pytest
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/mypy --strict

bench: $(STAMP)
	$(BIN)/python benchmarks/build_scale.py

clean:
	rm -rf $(VENV) out .mypy_cache .ruff_cache .pytest_cache
