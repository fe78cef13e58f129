# mk/build.mk - the host build of the firmware: build/host/libfirmware.{a,so}.
#
# Warnings are errors.  -mgeneral-regs-only makes any floating-point operation in the
# firmware a compile error on x86-64 (the firmware proper uses no floating point).

# V=1 shows every command.
V_CMD := $(if $(filter 1,$(V)),,@)
FW_SRC_DIR := $(TOP)/firmware/src
FW_INC_DIR := $(TOP)/firmware/include
FW_SRCS := $(sort $(wildcard $(FW_SRC_DIR)/*.c))
FW_HDRS := $(wildcard $(FW_INC_DIR)/*.h) $(wildcard $(FW_SRC_DIR)/*.h)

WARN_FLAGS := -Wall -Wextra -Werror -Wpedantic -Wshadow -Wconversion -Wstrict-prototypes \
              -Wmissing-prototypes -Wdouble-promotion -Wfloat-equal -Wvla -Wundef
C_STD := -std=c99
FW_CPPFLAGS = $(CFG_FLAGS) -I$(CFG_INC) -I$(FW_INC_DIR)
HOST_CFLAGS := $(C_STD) -O2 -g -fPIC -fno-fast-math -fno-strict-aliasing $(WARN_FLAGS)
NOFLOAT_FLAG := $(shell $(CC) -mgeneral-regs-only -x c -c /dev/null -o /dev/null 2>/dev/null && echo -mgeneral-regs-only)

# One object directory per (configuration, variant).  Variants:
#   host     the normal build (build/host points at this configuration's copy)
#   checked  -DIQP_CHECKED: every wrapping IQ narrowing traps
#   san      ASan + UBSan, trapping on signed overflow and every other undefined behaviour
#   observe  -DIQP_OBSERVE: the value probes of observe.h record every intermediate's range
#            (make fuzz runs it, for the overflow report's observed ranges)
define fw_variant
$(1)_DIR := $$(CFG_DIR)/$(1)
$(1)_OBJS := $$(patsubst $$(FW_SRC_DIR)/%.c,$$($(1)_DIR)/obj/%.o,$$(FW_SRCS))
$$($(1)_DIR)/obj/%.o: $$(FW_SRC_DIR)/%.c $$(FW_HDRS) $$(CFG_HDR)
	@mkdir -p $$(dir $$@)
	@echo "  CC [$(1)] $$(notdir $$<)"
	$$(V_CMD)$$(CC) $$(HOST_CFLAGS) $(2) $$(FW_CPPFLAGS) -c $$< -o $$@
$$($(1)_DIR)/libfirmware.a: $$($(1)_OBJS)
	@rm -f $$@
	$$(V_CMD)ar rcs $$@ $$^
$$($(1)_DIR)/libfirmware.so: $$($(1)_OBJS)
	$$(V_CMD)$$(CC) -shared $(3) -o $$@ $$^
endef

SAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
$(eval $(call fw_variant,host,$(NOFLOAT_FLAG),))
$(eval $(call fw_variant,checked,$(NOFLOAT_FLAG) -DIQP_CHECKED,))
$(eval $(call fw_variant,san,-DIQP_CHECKED $(SAN_FLAGS),$(SAN_FLAGS)))
$(eval $(call fw_variant,observe,$(NOFLOAT_FLAG) -DIQP_OBSERVE,))

HOST_LIB_A := $(host_DIR)/libfirmware.a
HOST_LIB_SO := $(host_DIR)/libfirmware.so

# build/host is the host build of the configuration selected on the command line.
$(TOP)/build/host: $(HOST_LIB_A) $(HOST_LIB_SO)
	@ln -sfn cfg/$(CFG_NAME)/host $(TOP)/build/host.tmp && mv -Tf $(TOP)/build/host.tmp $@
.PHONY: $(TOP)/build/host

# The Python binding (cffi, API mode) of one variant: checked against the headers by the C
# compiler when it is built.
define fw_binding
$$($(1)_DIR)/bind/.built: $$($(1)_DIR)/libfirmware.a $$(TOP)/tools/iqp/binding.py $$(FW_HDRS) | $$(PY)
	@echo "  BIND [$(1)] $$(CFG_NAME)"
	$$(V_CMD)$$(PY) -m iqp.binding build --variant $(1) --cfg-dir $$(CFG_DIR) $$(CFG_FLAGS) >/dev/null
	@touch $$@
endef
$(eval $(call fw_binding,host))
$(eval $(call fw_binding,checked))
$(eval $(call fw_binding,san))
$(eval $(call fw_binding,observe))
