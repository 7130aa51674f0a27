# mercator: the two commands are `make demo` and `make test` (both install what is missing first).
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
BUILD := build
ASAN := build-asan
FUZZ := build-fuzz
MERCATOR := $(BUILD)/bin/mercator
DATA := ../shared/data

.PHONY: all deps configure build test test-release test-asan demo bench format format-check fuzz clean

all: build

deps:
	@scripts/install-deps

$(BUILD)/build.ninja:
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

configure: deps $(BUILD)/build.ninja

build: configure
	cmake --build $(BUILD) -j $(JOBS)

test-release: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

$(ASAN)/build.ninja:
	cmake -S . -B $(ASAN) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMERCATOR_SANITIZE=ON $(CMAKE_FLAGS)

test-asan: deps $(ASAN)/build.ninja
	cmake --build $(ASAN) -j $(JOBS)
	cd $(ASAN) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/scripts/lsan.supp:print_suppressions=0 \
	  MERCATOR_SANITIZED=1 ctest --output-on-failure -j $(JOBS)

test: test-release test-asan

# make install PREFIX=P: the CLI, headers, static libraries, CMake package and pkg-config file.
PREFIX ?= /usr/local
.PHONY: install
install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

demo: build
	@scripts/demo $(MERCATOR)

bench: deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DMERCATOR_BENCH=ON $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j $(JOBS)
	@scripts/bench $(BUILD)

format:
	clang-format -i $$(git ls-files '*.cpp' '*.hpp')

format-check:
	clang-format --dry-run --Werror $$(git ls-files '*.cpp' '*.hpp')

$(FUZZ)/build.ninja:
	CXX=clang++ cmake -S . -B $(FUZZ) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMERCATOR_FUZZ=ON \
	  -DMERCATOR_TESTS=OFF $(CMAKE_FLAGS)

fuzz: deps $(FUZZ)/build.ninja
	cmake --build $(FUZZ) -j $(JOBS) --target fuzz_readers
	mkdir -p $(FUZZ)/corpus && cp -n fuzz/corpus/* $(FUZZ)/corpus/ 2>/dev/null || true
	$(FUZZ)/fuzz_readers -max_total_time=60 -timeout=10 -rss_limit_mb=2048 $(FUZZ)/corpus fuzz/corpus

clean:
	rm -rf $(BUILD) $(ASAN) $(FUZZ) demo-out
