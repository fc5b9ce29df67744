/* libFuzzer harness: the model-description handling of the bench's FMU loader
 * (controller/bench/src/backend_fmu.c, read_model_description + find_var, static there:
 * the file is included). Each input is written as <tmpdir>/modelDescription.xml. */
#include "../../controller/bench/src/backend_fmu.c"

static char dir[64];

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (!dir[0]) {
        snprintf(dir, sizeof dir, "/tmp/fivebar-fuzz-md-XXXXXX");
        if (!mkdtemp(dir)) abort();
    }
    char path[128];
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    FILE *f = fopen(path, "wb");
    if (!f) abort();
    fwrite(data, 1, size, f);
    fclose(f);
    model_desc md = {0};
    char msg[512] = "";
    if (read_model_description(dir, &md, msg, sizeof msg) == 0) {
        for (int i = 0; i < N_OUT; ++i) (void)find_var(&md, out_names[i]);
        (void)find_var(&md, "tau[1]");
        if (!md.id[0]) abort(); /* accepted without a model identifier */
        for (const char *c = md.id; *c; ++c) /* the identifier becomes a path: no '/', '.' */
            if (*c == '/' || *c == '.') abort();
    } else if (!msg[0]) {
        abort(); /* a refusal must say why */
    }
    md_free(&md);
    return 0;
}
