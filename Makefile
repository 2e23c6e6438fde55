# SAKI build entry points. Every target installs missing Debian packages first (scripts/install-deps.sh).
#   make demo    build, then run the bundled demo under out/demo/: tracking check, renders, a
#                synthetic stereo demonstration recorded, its object track recovered and
#                prepared into a skill, skill preparation, L1 assembly, target compilation, a whole-body plan and one
#                closed-loop S4 trial (can into the floor bin) and one S5 trial (pouring), with
#                key frames and the S4 log's plots
#   make test    build, then run every test (unit, slow, format) with CTest
#   make bench   build, then run the benchmarks; prints `BENCH <name> <value> <unit>` lines
#   make asan    AddressSanitizer + UndefinedBehaviorSanitizer build, unit tests
#   make format  clang-format every C++ file in place

BUILD_DIR ?= build
ASAN_DIR ?= build-asan
JOBS ?= $(shell nproc)
CTEST_ARGS ?=
SAKI = $(BUILD_DIR)/bin/saki

.PHONY: all deps configure build test test-unit demo bench asan format clean

all: build

deps:
	@scripts/install-deps.sh --check >/dev/null 2>&1 || scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) $(CTEST_ARGS)

test-unit: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) -L unit $(CTEST_ARGS)

demo: build
	@mkdir -p out/demo
	$(SAKI) sim --seconds 10
	$(SAKI) render --world camera_check --camera head_left -o out/demo/robot_head.png
	$(SAKI) render --world camera_check --camera overview --width 1280 --height 720 \
	  -o out/demo/robot_overview.png
	$(SAKI) record-demo --task can_disposal --seed 0 -o out/demo/recorded_can
	$(SAKI) recover out/demo/recorded_can --object can_0 -o out/demo/recorded_can.track.json \
	  --truth out/demo/recorded_can/ground_truth.track.json --plots out/demo/recorded_can_plots
	$(SAKI) prepare --track out/demo/recorded_can.track.json --task can_disposal \
	  -o out/demo/recorded_can.skill.json
	$(SAKI) prepare --track assets/demos/can_disposal.track.json --task can_disposal \
	  -o out/demo/can_disposal.skill.json --plots out/demo/can_disposal_plots
	$(SAKI) assemble --scene assets/scenes/l1.scene.json --goal assets/goals/l1.goal.json \
	  -o out/demo/l1.sequence.json
	$(SAKI) ground --sequence out/demo/l1.sequence.json --scene assets/scenes/l1.scene.json \
	  -o out/demo/l1.targets.json --plot out/demo/l1_targets.svg
	$(SAKI) plan --targets out/demo/l1.targets.json --scene assets/scenes/l1.scene.json \
	  --invocation 1-can_disposal -o out/demo/l1_can.plan.json --plots out/demo/plan_plots
	$(SAKI) run --world s4 --seed 0 -o out/demo/s4_seed0 --render out/demo/s4_seed0/keyframes
	@# S5 succeeds in 13 of 15 seeds (docs/execution.md), seed 0 among them.
	$(SAKI) run --world s5 --seed 0 -o out/demo/s5_seed0 --render out/demo/s5_seed0/keyframes
	$(SAKI) log plot out/demo/s4_seed0/run.log.jsonl -o out/demo/s4_seed0/plots

bench: build
	@bench/run.sh $(BUILD_DIR)

# -O1 -g1: half the compile time of -O2 -g under the sanitizers (measured: skill/prepare.cc 104 s
# -> 52 s), the level AddressSanitizer's documentation suggests, line tables kept for its reports.
asan: deps
	@cmake -S . -B $(ASAN_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSAKI_SANITIZE=ON \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_UNITY_BUILD=ON \
	  -DSAKI_BUILD_BENCH=OFF >/dev/null
	@cmake --build $(ASAN_DIR) -j $(JOBS)
	# intercept_tls_get_addr=0: GCC 12's sanitizer runtime misreads a dynamic TLS block (Mesa's, in
	# the renderer) as a pre-2.25 glibc header when its address happens to sit at a page offset of 16,
	# and LeakSanitizer's tracer then crashes at exit ("Tracer caught signal 11") with no report
	# (seen in CI on cli_record_demo). Our own TLS is static; Mesa's leaks are suppressed anyway.
	cd $(ASAN_DIR) && ASAN_OPTIONS=detect_leaks=1:intercept_tls_get_addr=0 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/scripts/lsan.supp ctest --output-on-failure -j $(JOBS) -L unit

format:
	clang-format -i $$(find src bench examples -name '*.h' -o -name '*.cc')

clean:
	rm -rf $(BUILD_DIR) $(ASAN_DIR) out
